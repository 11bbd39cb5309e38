// rave/experiment/merge.hpp - the shards of one experiment put back together (rave experiment
// merge), so that the tables equal a one-process run's except for timing figures.
//
// Every shard folder must hold a finished run (its manifest says complete) of the same
// experiment (the same file, data root and --scans, the same fingerprint: pipelines, plugin
// libraries, sequences, rave build) cut into the same n, each shard index at most once. Every
// cell of the experiment must have a record in the folder of the shard it belongs to
// (rave/experiment/shard.hpp); a cell of a shard not given, or one without a record, is
// missing, and the merge names them all. The output folder gets the same layout as a
// one-process run (estimates, truth, cell records and a manifest of shard 1/1), so it can be
// resumed or merged again.
#pragma once

#include <filesystem>
#include <vector>

#include "rave/experiment/cell_store.hpp"
#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

struct ShardFolder {
  std::filesystem::path dir;
  ShardManifest manifest;
};

// Reads every folder's manifest and checks that they are shards of one finished run.
// InputError naming the folders that disagree.
std::vector<ShardFolder> read_shards(const std::vector<std::filesystem::path>& dirs);

struct MergedRun {
  std::vector<CellResult> cells;         // every cell, in cells_of() order
  std::vector<bool> sequence_has_truth;  // per Experiment::sequences
  int threads = 1;                       // the shards' largest
  double wall_seconds = 0.0;             // the longest shard's
};

// `experiment` = the shards' source, loaded again (ExperimentSource::load). Checks its
// fingerprint against the shards', collects the records and copies the estimates, truth files
// and records into `out_dir`. InputError for a changed experiment or missing cells.
MergedRun merge_shards(const Experiment& experiment, const std::vector<ShardFolder>& shards,
                       const std::filesystem::path& out_dir);

}  // namespace rave::experiment
