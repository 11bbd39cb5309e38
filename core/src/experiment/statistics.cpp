// Per (pipeline, sequence) statistics over seeds and against a baseline
// (rave/experiment/statistics.hpp).
#include "rave/experiment/statistics.hpp"

#include <algorithm>
#include <cmath>

#include "rave/eval/oracle.hpp"

namespace rave::experiment {

namespace {

io::EstimateRow row_of(const EstimateForEval& e) {
  io::EstimateRow row;
  row.stamp = e.stamp;
  row.status = e.status;
  row.velocity = e.velocity;
  row.vz_observable = e.vz_observable;
  return row;
}

std::vector<io::EstimateRow> rows_of(std::span<const EstimateForEval> estimates) {
  std::vector<io::EstimateRow> rows;
  rows.reserve(estimates.size());
  for (const EstimateForEval& e : estimates) rows.push_back(row_of(e));
  return rows;
}

// sqrt(mean e^2) over the finite errors at `indices`; NaN when there is none.
double rmse_at(const std::vector<double>& errors, std::span<const std::size_t> indices) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i : indices) {
    if (std::isnan(errors[i])) continue;
    sum += errors[i] * errors[i];
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : NAN;
}

// The mean over seeds of each seed's RMSE at `indices`; NaN when a seed scored none of them.
double mean_rmse_at(const std::vector<const CellResult*>& runs,
                    std::span<const std::size_t> indices) {
  double sum = 0.0;
  for (const CellResult* r : runs) sum += rmse_at(r->error_norms, indices);
  return sum / static_cast<double>(runs.size());
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = i;
  return out;
}

std::size_t common_length(const std::vector<const CellResult*>& runs) {
  std::size_t n = runs.front()->error_norms.size();
  for (const CellResult* r : runs) n = std::min(n, r->error_norms.size());
  return n;
}

double mean_of(const std::vector<double>& values) {
  double sum = 0.0;
  std::size_t n = 0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    sum += v;
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : NAN;
}

// The scans both groups scored (in at least one seed each: a seed that loses track on a stretch
// of scans, or whose filter refuses them, must not take that stretch out of the comparison), and
// per scan the mean |e| over the seeds of each group that scored it.
struct PairedScans {
  std::vector<std::size_t> scans;
  std::vector<double> difference;  // mean |e| of the pipeline minus the baseline's
};

PairedScans paired_scans(const std::vector<const CellResult*>& runs,
                         const std::vector<const CellResult*>& baseline) {
  PairedScans p;
  const std::size_t n = std::min(common_length(runs), common_length(baseline));
  const auto mean_at = [](const std::vector<const CellResult*>& group, std::size_t k) -> double {
    double sum = 0.0;
    std::size_t n = 0;
    for (const CellResult* r : group) {
      if (std::isnan(r->error_norms[k])) continue;
      sum += r->error_norms[k];
      ++n;
    }
    return n > 0 ? sum / static_cast<double>(n) : NAN;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const double a = mean_at(runs, k), b = mean_at(baseline, k);
    if (std::isnan(a) || std::isnan(b)) continue;
    p.scans.push_back(k);
    p.difference.push_back(a - b);
  }
  return p;
}

BaselineComparison compare(const std::vector<const CellResult*>& runs,
                           const std::vector<const CellResult*>& baseline, std::size_t index) {
  BaselineComparison c;
  c.baseline = index;
  const PairedScans paired = paired_scans(runs, baseline);
  c.paired_scans = paired.scans.size();
  if (paired.scans.empty()) return c;
  c.rmse_difference = mean_rmse_at(runs, paired.scans) - mean_rmse_at(baseline, paired.scans);
  std::vector<std::size_t> picked(paired.scans.size());
  c.difference_interval =
      moving_block_bootstrap(paired.scans.size(), [&](std::span<const std::size_t> positions) {
        for (std::size_t i = 0; i < positions.size(); ++i) picked[i] = paired.scans[positions[i]];
        return mean_rmse_at(runs, picked) - mean_rmse_at(baseline, picked);
      });
  c.wilcoxon = wilcoxon_signed_rank(paired.difference);
  return c;
}

GroupStatistics summarise(const Experiment& experiment,
                          const std::vector<const CellResult*>& runs) {
  GroupStatistics g;
  g.pipeline = runs.front()->cell.pipeline;
  g.sequence = runs.front()->cell.sequence;
  g.seeds = runs.size();
  std::vector<double> rmse, catastrophic, oracle_catastrophic;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  const std::vector<std::size_t> every = all_indices(common_length(runs));
  for (const CellResult* r : runs) {
    rmse.push_back(rmse_of(r->error_norms));
    catastrophic.push_back(share_above(r->error_norms, experiment.catastrophic_bound));
    oracle_catastrophic.push_back(r->oracle_catastrophic_rate);
    axis_sum += r->score.errors.rmse;
  }
  g.rmse = mean_interval(rmse);
  g.axis_rmse = axis_sum / static_cast<double>(runs.size());
  g.catastrophic_rate = mean_of(catastrophic);
  g.oracle_catastrophic_rate = mean_of(oracle_catastrophic);
  g.bootstrap = moving_block_bootstrap(every.size(), [&](std::span<const std::size_t> indices) {
    return mean_rmse_at(runs, indices);
  });
  return g;
}

}  // namespace

std::vector<EstimateForEval> oracle_estimates(std::span<const Scan> scans) {
  std::vector<EstimateForEval> out;
  const bool labelled = !scans.empty() && std::all_of(scans.begin(), scans.end(),
                                                      [](const Scan& s) { return s.has_labels(); });
  if (!labelled) return out;
  out.reserve(scans.size());
  for (const Scan& scan : scans) out.push_back(for_eval(oracle_estimate(scan)));
  return out;
}

void score_scans(CellResult& result, const SequenceRun& run, const LoadedSequence& sequence) {
  if (!sequence.has_truth) return;
  result.error_norms = scan_error_norms(run.estimates, sequence.truth);
  if (sequence.oracle.empty()) return;
  const OracleComparison c =
      compare_to_oracle(rows_of(run.estimates), rows_of(sequence.oracle), sequence.truth);
  result.oracle_catastrophic_rate = c.catastrophic_rate;
}

double rmse_of(std::span<const double> error_norms) {
  double sum = 0.0;
  std::size_t n = 0;
  for (double e : error_norms) {
    if (std::isnan(e)) continue;
    sum += e * e;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : NAN;
}

double share_above(std::span<const double> error_norms, double bound) {
  std::size_t scored = 0, above = 0;
  for (double e : error_norms) {
    if (std::isnan(e)) continue;
    ++scored;
    if (e > bound) ++above;
  }
  return scored > 0 ? static_cast<double>(above) / static_cast<double>(scored) : NAN;
}

int BaselineComparison::significance() const {
  if (difference_interval.low > 0.0) return 1;
  if (difference_interval.high < 0.0) return -1;
  return 0;
}

std::vector<const CellResult*> runs_of(std::span<const CellResult> cells, std::size_t pipeline,
                                       std::size_t sequence) {
  std::vector<const CellResult*> out;
  for (const CellResult& r : cells) {
    if (r.cell.pipeline == pipeline && r.cell.sequence == sequence) out.push_back(&r);
  }
  std::sort(out.begin(), out.end(), [](const CellResult* a, const CellResult* b) {
    return a->cell.seed_index < b->cell.seed_index;
  });
  return out;
}

std::vector<GroupStatistics> table_statistics(const Experiment& experiment, const TableSpec& table,
                                              std::span<const CellResult> cells) {
  const auto scored = [](std::vector<const CellResult*> runs) {
    std::erase_if(runs, [](const CellResult* r) { return !r->has_truth || r->score.scored == 0; });
    return runs;
  };
  std::vector<GroupStatistics> out;
  for (std::size_t p : table.pipelines) {
    for (std::size_t s : table.sequences) {
      const auto runs = scored(runs_of(cells, p, s));
      if (runs.empty()) continue;
      GroupStatistics g = summarise(experiment, runs);
      if (table.baseline && *table.baseline != p) {
        const auto baseline = scored(runs_of(cells, *table.baseline, s));
        if (!baseline.empty()) g.versus_baseline = compare(runs, baseline, *table.baseline);
      }
      out.push_back(std::move(g));
    }
  }
  return out;
}

}  // namespace rave::experiment
