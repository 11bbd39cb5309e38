// rave/eval.hpp - scoring estimates against ground truth.
//
// Errors are taken over the emitted estimates (status ok or zero_velocity) whose stamp lies
// within the truth's time span, the truth linearly interpolated at each estimate's stamp.
// Coverage = emitted estimates / truth rows: a method that fails or is filtered out on a scan
// loses coverage instead of hiding its error. It counts one truth row per scan, so with more
// emitted estimates than truth rows it is NaN (not measured), not a ratio over 1.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rave/pipeline/pipeline.hpp"
#include "rave/scan.hpp"

namespace rave {

struct AxisErrors {
  Eigen::Vector3d rmse = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d mae = Eigen::Vector3d::Constant(NAN);
  bool vz_observable = true;  // false when every estimate was 2-D: vz is not scored
};

struct EvalSummary {
  std::size_t truth_rows = 0;
  std::size_t estimates = 0;
  std::size_t emitted = 0;  // ok + zero_velocity
  std::size_t ok = 0, zero_velocity = 0, rejected = 0, failed = 0;
  std::size_t scored = 0;  // emitted and inside the truth's time span
  double coverage = 0.0;   // emitted / truth_rows; NaN when emitted > truth_rows
  AxisErrors errors;
  double speed_rmse = NAN;  // RMSE of |v| (observable axes)
};

// Linear interpolation of the truth at `stamp`; nullopt outside [first, last] stamp.
std::optional<Eigen::Vector3d> interpolate_truth(std::span<const TruthSample> truth, double stamp);

// One estimate as scoring sees it: from a ScanEstimate in memory or a row of an estimates file.
struct EstimateForEval {
  double stamp;
  EstimateStatus status;
  Eigen::Vector3d velocity;
  bool vz_observable;

  bool emitted() const { return is_emitted(status); }
};

EstimateForEval for_eval(const ScanEstimate& estimate);

EvalSummary evaluate(std::span<const EstimateForEval> estimates,
                     std::span<const TruthSample> truth);

// Inlier precision and recall against a scan's labels (1 static, 0 moving, < 0 unknown): an
// inlier is a positive, a static detection the truth. Detections without a label are skipped.
struct InlierScore {
  bool labelled = false;  // some scan carried labels
  std::size_t true_positives = 0, false_positives = 0, false_negatives = 0;

  void add(const Scan& scan, std::span<const uint8_t> inlier_mask);
  double precision() const;  // NaN without labels or without a positive
  double recall() const;     // NaN without labels or without a static detection
};

// rave eval's outputs; missing values follow rave/io/number_format.hpp (n/a, null).
std::string format_summary_table(const EvalSummary& summary);
std::string format_summary_json(const EvalSummary& summary);
// `object` (one of the JSON objects above) with `members` (", \"key\": value, ...") added at its
// end: how rave eval's optional parts (the oracle, the clock offset) join its summary.
std::string append_json_members(std::string object, const std::string& members);

}  // namespace rave
