// rave/experiment/schema.hpp - the experiment file: which pipelines run on which sequences, and
// which tables show them.
//
//   [experiment]  threads = 2, isolate = false, cell_timeout_s = 0 (no limit)
//   [[pipeline]]  name, config (a pipeline TOML), optional label, filter, zero_velocity
//   [[sequence]]  name, path (anything io::open_source reads, synthetic:NAME included),
//                 optional truth, topic, fields, truth_topic, radar_translation = [x, y, z],
//                 radar_rpy_deg = [roll, pitch, yaw]
//   [[table]]     name, optional title, pipelines = [...], sequences = [...] (default: all)
//   [plots]       pipelines = [...] drawn against the truth over time
//
// Paths are relative to the experiment file. Every error names the file, the line, the table
// ("[[pipeline]] 2") and the key. The pipeline configs are loaded (and checked) here; the
// sequences are only described: reading them is the runner's job.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/io/scan_source.hpp"

namespace rave::experiment {

struct PipelineSpec {
  std::string name;   // unique; names output files
  std::string label;  // for tables (default: the name)
  Config config;      // with the experiment's filter / zero_velocity switches applied
};

struct SequenceSpec {
  std::string name;  // unique; names output files and table columns
  std::filesystem::path path;
  io::SourceOptions options;
};

struct TableSpec {
  std::string name, title;
  std::vector<std::size_t> pipelines, sequences;  // indices into Experiment's lists
};

struct Experiment {
  std::filesystem::path file;
  int threads = 2;
  // Each cell in a child process (rave/experiment/isolated_cells.hpp); a time limit per cell
  // [s] (0: none) can only be enforced on a child, so a limit turns isolation on.
  bool isolate = false;
  double cell_timeout_s = 0.0;
  std::vector<PipelineSpec> pipelines;
  std::vector<SequenceSpec> sequences;
  std::vector<TableSpec> tables;  // an "all" table of everything when the file has none
  std::vector<std::string> plot_pipelines;
};

// Whether the file must list [[sequence]]s; `optional` when the command line gives the sequence.
enum class Sequences { required, optional };

// A [[sequence]] with `pattern` instead of `path` stands for every sequence the pattern matches
// (rave/io/sequence_pattern.hpp), in its stable order; `{data_root}` in a pattern or path is
// replaced by `data_root` when given (rave experiment --data-root), else by [experiment]
// data_root, relative to the experiment file.
Experiment load_experiment(const std::filesystem::path& file, Sequences sequences,
                           const std::filesystem::path& data_root = {});
// The same from text; `file` names it in messages and is the base of relative paths.
Experiment parse_experiment(const std::string& text, const std::filesystem::path& file,
                            Sequences sequences, const std::filesystem::path& data_root = {});

// Replaces the file's sequences by one (rave experiment --scans): every table then has this one
// column.
void use_only_sequence(Experiment& experiment, SequenceSpec sequence);

// A name fit for a file: every character but [A-Za-z0-9._-] becomes '_'.
std::string file_name(std::string name);

}  // namespace rave::experiment
