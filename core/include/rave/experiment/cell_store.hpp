// rave/experiment/cell_store.hpp - an experiment's output folder as a store of finished cells,
// so that a run can be resumed and shards merged.
//
//   DIR/shard.toml                 the manifest: how the experiment was given (file, data root,
//                                  --scans), its fingerprint, the shard i/n, the sequences read
//   DIR/cells/<cell_key>.toml      one record per finished cell: its input hash, its outcome and
//                                  every figure the tables show (numbers to 17 digits, so that
//                                  tables made from records equal tables made in memory)
//   DIR/estimates/<cell_key>.csv   its estimates (ok cells)
//   DIR/truth/<sequence>.csv       each sequence's ground truth
// Every file is written to a temporary name and renamed (rave/io/atomic_file.hpp), the record
// after the estimates: a run killed at any point leaves whole records of whole cells, and a cell
// without a record is not finished.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/experiment/shard.hpp"

namespace rave::experiment {

// How the experiment was given on the command line, so that a merge can read it again.
struct ExperimentSource {
  std::filesystem::path file;                // as given (relative to working_dir)
  std::filesystem::path working_dir;         // absolute
  std::filesystem::path data_root;           // --data-root, as given; empty: none
  std::optional<SequenceSpec> one_sequence;  // --scans and its options

  // Reads the experiment; relative paths are taken from the current folder, so the caller runs
  // it in working_dir (rave experiment merge does).
  Experiment load() const;
};

struct LoadedSequenceInfo {
  std::size_t index = 0;  // into Experiment::sequences
  bool has_truth = false;
};

struct ShardManifest {
  ExperimentSource source;
  std::string fingerprint;  // experiment_fingerprint()
  Shard shard;
  int threads = 1;
  double wall_seconds = 0.0;
  bool complete = false;  // every cell of the shard has a record
  std::vector<LoadedSequenceInfo> sequences;
};

struct StoredCell {
  CellResult result;  // without estimates_csv (it is in the estimates file)
  std::string hash;   // the cell's input hash when it was run
};

// The record's text, and back. parse_cell_record() throws InputError naming `file` and the key.
std::string format_cell_record(const Experiment& experiment, const CellResult& result,
                               const std::string& hash);
StoredCell parse_cell_record(const Experiment& experiment, const Cell& cell,
                             const std::string& text, const std::string& file);

class CellStore {
 public:
  explicit CellStore(std::filesystem::path dir) : dir_(std::move(dir)) {}
  const std::filesystem::path& dir() const { return dir_; }
  // estimates/, truth/, cells/ under DIR. InputError when they cannot be made.
  void create_folders() const;

  std::filesystem::path record_file(const Experiment& experiment, const Cell& cell) const;
  // Writes an ok cell's estimates, then its record (both atomically); frees estimates_csv.
  void save(const Experiment& experiment, CellResult& result, const std::string& hash) const;
  // The cell's record; nullopt when it has none. InputError when it is unreadable.
  std::optional<StoredCell> load(const Experiment& experiment, const Cell& cell) const;

  void save_manifest(const ShardManifest& manifest) const;
  // InputError "DIR: not an experiment output folder ..." when there is no manifest.
  ShardManifest load_manifest() const;

 private:
  std::filesystem::path dir_;
};

}  // namespace rave::experiment
