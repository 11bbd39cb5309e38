// rave/experiment/fingerprint.hpp - what a cell's result depends on, as a hash, so that a
// resumed run reuses a stored cell only when nothing it was computed from has changed, and a
// merge refuses shards of another experiment or another rave.
//
// A cell's input hash covers:
//   - rave: its version and the content of the running executable (a rebuilt rave with another
//     pipeline stage gives another hash; an identical rebuild does not);
//   - the pipeline: its name, the config file's text, the effective options (so that the
//     experiment's filter / zero_velocity switches, or a sweep's values, count) and the content of
//     the rejector's and the solver's plugin libraries;
//   - the sequence: its name, path and reader options, and the content it was read as (every
//     scan's stamp, detections, SNR and labels, and the truth), whatever the format;
//   - the cell's key (rave/experiment/runner.hpp: cell_key).
// The hash is 64-bit FNV-1a: made to notice changes, not to resist forgery.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/loader.hpp"

namespace rave::experiment {

// Incremental 64-bit FNV-1a. Numbers are hashed by their bytes, strings with their length, so
// that ("ab", "c") and ("a", "bc") differ.
class Hasher {
 public:
  Hasher& bytes(const void* data, std::size_t size);
  Hasher& text(std::string_view s);
  Hasher& number(double value);
  Hasher& integer(uint64_t value);
  uint64_t value() const { return state_; }
  std::string hex() const;  // 16 lower-case hex digits

 private:
  uint64_t state_ = 0xcbf29ce484222325ull;
};

// The content hash of a file (hex); InputError naming the file when it cannot be read.
std::string file_hash(const std::filesystem::path& file);

// "rave <version> <hash of /proc/self/exe>".
std::string rave_identity();

// The pipeline's name, config text, effective options and plugin libraries (from `registry`).
std::string pipeline_fingerprint(const PipelineSpec& pipeline, const PluginRegistry& registry);

// The sequence's name, path, options and the content it was read as.
std::string sequence_fingerprint(const SequenceSpec& spec, const LoadedSequence& loaded);

// What every cell of an experiment shares: rave and each pipeline, computed once.
struct Fingerprints {
  std::string rave;
  std::vector<std::string> pipelines;  // per Experiment::pipelines
  std::vector<std::string> sequences;  // per Experiment::sequences; empty until it is loaded
};
Fingerprints experiment_fingerprints(const Experiment& experiment, const PluginRegistry& registry);

// The experiment as shards must share it to be merged: rave, the pipelines, the sequences'
// names, paths and options (not their content: that is in each cell's hash).
std::string experiment_fingerprint(const Experiment& experiment, const Fingerprints& prints);

// The cell's input hash; needs the sequence's fingerprint.
std::string cell_hash(const Experiment& experiment, const Fingerprints& prints, const Cell& cell);

}  // namespace rave::experiment
