// rave/experiment/execute.hpp - an experiment's cells run into an output folder: rave experiment
// without the command line.
//
// The steps: load the plugins; check every pipeline (in a child process for an isolated one);
// take the shard's cells (rave/experiment/shard.hpp); read the sequences they need and write
// their truth files; hash each cell's inputs (rave/experiment/fingerprint.hpp); with `resume`,
// reuse every cell whose record (rave/experiment/cell_store.hpp) is ok and has the same hash;
// run the others, in-process on `threads` threads, or each in a child process
// (rave/experiment/isolated_cells.hpp) when the experiment says `isolate = true` or
// `cell_timeout_s`, or when the pipeline's plugins come from outside this rave's own plugin
// folder; store each cell as it ends. A cell that throws is `failed`, one whose process dies of a
// signal `crashed`, one past the limit `timeout`; the others go on.
#pragma once

#include <cstdio>
#include <filesystem>
#include <vector>

#include "rave/experiment/cell_store.hpp"
#include "rave/experiment/progress.hpp"
#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/experiment/shard.hpp"

namespace rave::experiment {

struct ExecuteOptions {
  std::filesystem::path out_dir;
  ExperimentSource source;  // recorded in the manifest, for a merge
  Shard shard;
  bool resume = false;
  int threads = 2;
  std::FILE* log = stderr;  // notes, progress, summary
  bool terminal = false;    // log is a terminal: one updating progress line
};

struct ExecuteResult {
  std::vector<CellResult> cells;         // the shard's, in cells_of() order
  std::vector<bool> sequence_has_truth;  // per Experiment::sequences (false where not read)
  std::size_t reused = 0, computed = 0;
};

// `registry` holds the experiment's plugins (load_plugins): loaded once by the caller, it also
// serves the odometry table of the same run.
ExecuteResult execute(const Experiment& experiment, const PluginRegistry& registry,
                      const ExecuteOptions& options);

// Whether the cells of this pipeline run in a child process: `isolate` or a time limit in the
// experiment, or a plugin library outside PluginRegistry::bundled_path().
bool needs_isolation(const Experiment& experiment, const PipelineSpec& pipeline,
                     const PluginRegistry& registry);

}  // namespace rave::experiment
