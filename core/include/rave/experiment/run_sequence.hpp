// rave/experiment/run_sequence.hpp - one pipeline over one sequence, scored: the loop that
// `rave estimate`, `rave experiment`, the accuracy suite and the pipeline benchmarks share.
//
// The pipeline starts afresh (Pipeline::reset(): no warm start from an earlier sequence) and
// sees the scans in order, scan k with scan index k (its random stream). Each estimate goes to
// the optional observer as it is made (to write a row, count progress) and is kept in compact
// form for the score; the full ScanEstimate (inlier mask, statistics) is not kept.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "rave/eval.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/scan.hpp"

namespace rave {

// Median, 95th percentile and mean of the pipeline's own per-scan time (ScanEstimate::runtime_us).
struct TimingSummary {
  double median_us = NAN, p95_us = NAN, mean_us = NAN;
};

// The q-quantile, linearly interpolated between the order statistics; NaN when empty.
double quantile(std::vector<double> values, double q);
TimingSummary summarize_times(const std::vector<double>& runtimes_us);

struct SequenceRun {
  std::size_t scans = 0, detections = 0;  // the scans estimated
  // Scans the stream's stamp policy dropped (a stamp equal to or before the last one, or not
  // finite: rave/pipeline/scan_stream.hpp); they get no estimate.
  std::size_t dropped_scans = 0;
  std::vector<EstimateForEval> estimates;  // one per scan, in order
  std::vector<double> runtimes_us;         // one per scan
  InlierScore inliers;                     // against the scans' labels, where they have some
  bool has_truth = false;
  // Against the truth when there is one; without, only the status counts are meaningful.
  EvalSummary score;
};

using ScanObserver = std::function<void(const Scan& scan, const ScanEstimate& estimate)>;

// Scans read from a source (streamed: only one scan is held); truth = source.truth().
SequenceRun run_sequence(Pipeline& pipeline, io::ScanSource& source,
                         const ScanObserver& observe = {});
// Scans already in memory, shared read-only (the experiment's, a benchmark's); `truth` as
// ScanSource::truth() gives it (nullptr: none).
SequenceRun run_sequence(Pipeline& pipeline, std::span<const Scan> scans,
                         const std::vector<TruthSample>* truth, const ScanObserver& observe = {});

}  // namespace rave
