#include "rave/experiment/run_sequence.hpp"

#include <algorithm>
#include <cmath>

#include "rave/pipeline/scan_stream.hpp"

namespace rave {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(position));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (position - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

TimingSummary summarize_times(const std::vector<double>& runtimes_us) {
  TimingSummary t;
  t.median_us = quantile(runtimes_us, 0.5);
  t.p95_us = quantile(runtimes_us, 0.95);
  if (!runtimes_us.empty()) {
    double total = 0.0;
    for (double v : runtimes_us) total += v;
    t.mean_us = total / static_cast<double>(runtimes_us.size());
  }
  return t;
}

namespace {

// The one per-scan loop. `next` lends the next scan (nullptr after the last).
template <class NextScan>
SequenceRun run_scans(Pipeline& pipeline, NextScan next, const ScanObserver& observe) {
  SequenceRun run;
  // The same loop body as rave_ros_node: scan index and stamp policy from one ScanStream.
  ScanStream stream(pipeline);
  stream.reset();
  for (const Scan* scan = next(); scan != nullptr; scan = next()) {
    const StreamResult& result = stream.push(*scan);
    if (!result.estimated()) {
      ++run.dropped_scans;
      continue;
    }
    const ScanEstimate& e = result.estimate;
    run.estimates.push_back(for_eval(e));
    run.runtimes_us.push_back(e.runtime_us);
    run.inliers.add(*scan, e.inlier_mask);
    ++run.scans;
    run.detections += scan->size();
    if (observe) observe(*scan, e);
  }
  return run;
}

void score_against(SequenceRun& run, const std::vector<TruthSample>* truth) {
  run.has_truth = truth != nullptr;
  run.score = truth != nullptr ? evaluate(run.estimates, *truth) : evaluate(run.estimates, {});
}

}  // namespace

SequenceRun run_sequence(Pipeline& pipeline, io::ScanSource& source, const ScanObserver& observe) {
  Scan buffer;
  SequenceRun run = run_scans(
      pipeline, [&]() -> const Scan* { return source.next(buffer) ? &buffer : nullptr; }, observe);
  score_against(run, source.truth());
  return run;
}

SequenceRun run_sequence(Pipeline& pipeline, std::span<const Scan> scans,
                         const std::vector<TruthSample>* truth, const ScanObserver& observe) {
  std::size_t k = 0;
  SequenceRun run = run_scans(
      pipeline, [&]() -> const Scan* { return k < scans.size() ? &scans[k++] : nullptr; }, observe);
  score_against(run, truth);
  return run;
}

}  // namespace rave
