// rave/eval.hpp - scoring estimates against ground truth.
//
// Errors are taken over the emitted estimates (status ok or zero_velocity) whose stamp lies
// within the truth's time span, the truth linearly interpolated at each estimate's stamp.
// Coverage = emitted estimates / truth rows: a method that fails or is filtered out on a scan
// loses coverage instead of hiding its error.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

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
  std::size_t emitted = 0;          // ok + zero_velocity
  std::size_t ok = 0, zero_velocity = 0, rejected = 0, failed = 0;
  std::size_t scored = 0;           // emitted and inside the truth's time span
  double coverage = 0.0;            // emitted / truth_rows
  AxisErrors errors;
  double speed_rmse = NAN;          // RMSE of |v| (observable axes)
};

// Linear interpolation of the truth at `stamp`; nullopt outside [first, last] stamp.
std::optional<Eigen::Vector3d> interpolate_truth(std::span<const TruthSample> truth, double stamp);

struct EstimateForEval {
  double stamp;
  bool emitted;
  std::string_view status;
  Eigen::Vector3d velocity;
  bool vz_observable;
};

EvalSummary evaluate(std::span<const EstimateForEval> estimates, std::span<const TruthSample> truth);

// How the score tables and JSON print a number: with `format`, or "n/a" / null when not finite.
std::string format_score(double v, const char* format = "%.4f");
std::string format_score_json(double v);

std::string format_summary_table(const EvalSummary& summary);
std::string format_summary_json(const EvalSummary& summary);

}  // namespace rave
