// rave/experiment/runner.hpp - an experiment as a list of cells run on a thread pool.
//
// A cell is one pipeline (a [[sweep]]'s combination among them) on one sequence with one seed.
// run_cell() is
// a pure function of its cell and its inputs: it writes nothing and its result depends neither
// on the thread nor on the order cells run in (timing figures aside). Everything that outlives
// a cell (the estimates file, the tables) is made from CellResults by the caller and by
// rave/experiment/reports.hpp, so that cells are sharded (shard.hpp), resumed (cell_store.hpp)
// or run in a child process (isolated_cells.hpp) without changing what they compute; execute.hpp
// puts those together.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rave/eval.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/loader.hpp"

namespace rave::experiment {

// The unit of sharding, resuming (its input hash) and crash isolation. Whatever a cell grows
// (a seed, a sweep's values) must also go into cell_key(), which names its files and orders the
// shards, so that two cells never share a key.
struct Cell {
  // Index into Experiment::pipelines; a swept pipeline's values are its PipelineSpec's
  // sweep_values (and already in its config).
  std::size_t pipeline = 0;
  std::size_t sequence = 0;    // index into Experiment::sequences
  std::size_t seed_index = 0;  // 0..PipelineSpec::seeds-1
  // The [pipeline] seed this run uses instead of its config's: run_seed(experiment, seed_index)
  // in a seeded experiment, nullopt (the config's own seed) otherwise.
  std::optional<uint64_t> seed{};

  friend bool operator==(const Cell&, const Cell&) = default;
  friend auto operator<=>(const Cell&, const Cell&) = default;
};

// The cells some table needs, each once, in (pipeline, sequence, seed index) order.
std::vector<Cell> cells_of(const Experiment& experiment);

// A sequence read into memory once, then shared read-only by the cells that run on it.
struct LoadedSequence {
  std::vector<Scan> scans;
  std::vector<TruthSample> truth;
  bool has_truth = false;
  std::vector<std::string> notes;  // the reader's (rows skipped, truth topic chosen, ...)
  // The oracle's estimates (rave/eval/oracle.hpp), one per scan, when every scan carries
  // static/moving labels (synthetic: sequences); empty otherwise.
  std::vector<EstimateForEval> oracle;

  const std::vector<TruthSample>* truth_or_null() const { return has_truth ? &truth : nullptr; }
};

LoadedSequence load_sequence(const SequenceSpec& sequence);

// How a cell ended. Only `ok` cells have figures; the others are marked in the tables.
enum class CellOutcome { ok, failed, crashed, timeout };
// "ok", "failed", "crashed", "timeout": as the tables and the cell records write it.
const char* outcome_name(CellOutcome outcome);

struct CellResult {
  Cell cell;
  CellOutcome outcome = CellOutcome::ok;
  // failed: the error's message; crashed: the signal ("SIGSEGV"); timeout: the limit ("5 s").
  std::string outcome_detail;
  std::size_t scans = 0, detections = 0;
  bool has_truth = false;
  EvalSummary score;
  TimingSummary timing;
  InlierScore inliers;
  double wall_seconds = 0.0;
  std::string estimates_csv;   // the cell's estimates in rave estimate's format
  std::string estimates_file;  // where reports say it is: estimates/<pipeline>__<sequence>.csv
  // For the statistics of rave/experiment/reports.hpp (kept by whatever stores a cell): per
  // estimate, |v_est - v_true| where scored, else NaN (rave/eval/statistics.hpp), and the
  // catastrophic rate against the sequence's oracle (NaN without one).
  std::vector<double> error_norms;
  double oracle_catastrophic_rate = NAN;
};

// "<pipeline>__<sequence>" (file_name() of each), in a seeded experiment
// "<pipeline>__<sequence>__seed<i>": unique per cell, names its files.
std::string cell_key(const Experiment& experiment, const Cell& cell);
// estimates/<cell_key>.csv, relative to the output folder.
std::string estimates_file_of(const Experiment& experiment, const Cell& cell);

struct CellInput {
  const Experiment& experiment;
  const LoadedSequence& sequence;
  const PluginRegistry& registry;
};

CellResult run_cell(const Cell& cell, const CellInput& input);

// Runs fn(i) for i in [0, n) on `threads` threads (the caller's among them); the first
// exception stops the others from starting new items and is rethrown.
void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

// Called once per finished cell, from its worker thread but one call at a time: `done` cells
// of `total` are finished.
using CellDone = std::function<void(CellResult& result, std::size_t done, std::size_t total)>;

// Positions into `cells`, longest sequence first (so that every worker stays busy to the end).
std::vector<std::size_t> longest_first(const std::vector<Cell>& cells,
                                       const std::vector<LoadedSequence>& sequences);

// run_cell(), with an exception turned into a `failed` result carrying its message.
CellResult run_cell_or_fail(const Cell& cell, const CellInput& input);

// Runs the cells on `threads` threads, longest sequence first (both threads stay busy to the
// end); a cell that throws is `failed` and the others go on. Results come back in the order of
// `cells`.
std::vector<CellResult> run_cells(const std::vector<Cell>& cells, const Experiment& experiment,
                                  const std::vector<LoadedSequence>& sequences,
                                  const PluginRegistry& registry, int threads,
                                  const CellDone& on_done = {});

// One registry for every pipeline of the experiment: the union of their search paths.
void load_plugins(const Experiment& experiment, PluginRegistry& registry);

}  // namespace rave::experiment
