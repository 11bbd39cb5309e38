// rave/experiment/statistics.hpp - what an experiment's tables say about how sure they are: per
// (pipeline, sequence) the runs over seeds summarised, and the paired comparison with a baseline.
// The method (docs/experiments.md) in short, on the error norm |e| = |v_est - v_true| per scan:
//   - RMSE of |e| per seed; its mean over seeds with the Student-t 95 % interval over seeds
//     (zero width for a pipeline run once, declared deterministic with seeds = 1);
//   - the data's own uncertainty: a moving-block bootstrap over scans (blocks of ceil(sqrt(n))
//     consecutive scans, 2000 resamples, fixed seed) of that mean, 95 % percentile interval;
//   - against the table's baseline, on the scans both score (each in at least one seed; each
//     seed's RMSE over the ones it scored): the RMSE difference
//     with a paired moving-block bootstrap interval (the same resampled scans for both; marked
//     significant when the 95 % interval excludes 0) and Wilcoxon's signed-rank test of the
//     per-scan differences of |e| (mean over seeds);
//   - catastrophic rate: share of the scored scans with |e| above Experiment::catastrophic_bound;
//     with an oracle also rave/eval/oracle.hpp's (|e| > 0.3 m/s and > 5x the oracle's |e|).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "rave/eval/statistics.hpp"
#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

// LoadedSequence::oracle: the oracle's estimate of each scan, empty unless every scan is labelled.
std::vector<EstimateForEval> oracle_estimates(std::span<const Scan> scans);

// CellResult::error_norms and oracle_catastrophic_rate from the cell's run.
void score_scans(CellResult& result, const SequenceRun& run, const LoadedSequence& sequence);

// sqrt(mean e^2) over the finite error norms (one run's RMSE of |e|); NaN without one.
double rmse_of(std::span<const double> error_norms);
// The share of the finite error norms above `bound`; NaN without one.
double share_above(std::span<const double> error_norms, double bound);

struct BaselineComparison {
  std::size_t baseline = 0;      // index into Experiment::pipelines
  std::size_t paired_scans = 0;  // scored by both pipelines, each in at least one seed
  double rmse_difference =
      NAN;  // RMSE |e| of this pipeline minus the baseline's (means over seeds)
  BootstrapInterval difference_interval;  // paired moving-block bootstrap
  WilcoxonResult wilcoxon;                // per-scan |e| differences

  // -1: significantly lower RMSE than the baseline; +1: higher; 0: not significant at 5 %.
  int significance() const;
};

struct GroupStatistics {
  std::size_t pipeline = 0, sequence = 0;
  std::size_t seeds = 0;  // runs summarised (those with scored scans)
  MeanInterval rmse;      // RMSE of |e| per seed: mean and t-interval over seeds
  Eigen::Vector3d axis_rmse = Eigen::Vector3d::Constant(NAN);  // per axis, mean over seeds
  BootstrapInterval bootstrap;                        // of rmse.mean, scans resampled in blocks
  double catastrophic_rate = NAN;                     // mean over seeds
  double oracle_catastrophic_rate = NAN;              // mean over seeds; NaN without an oracle
  std::optional<BaselineComparison> versus_baseline;  // for every pipeline but the baseline
};

// The cells of (pipeline, sequence), in seed order.
std::vector<const CellResult*> runs_of(std::span<const CellResult> cells, std::size_t pipeline,
                                       std::size_t sequence);

// Per pipeline x sequence of `table` (row-major, the table's order) that has runs with truth.
std::vector<GroupStatistics> table_statistics(const Experiment& experiment, const TableSpec& table,
                                              std::span<const CellResult> cells);

}  // namespace rave::experiment
