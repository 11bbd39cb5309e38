// rave/eval/oracle.hpp - the oracle of a labelled sequence, and an estimator scored against it.
//
// The oracle is least squares on the truly static detections of a scan (scan.label == 1) at their
// reported positions: what an estimator would reach if it knew which detections are static. It
// is the floor for any estimator of that scan (with errors in the variables, LS is not the exact
// optimum, but no per-scan estimator that sees the same detections does clearly better), so
// "1.2x the oracle" reads as "20 % worse than knowing the inliers", whatever the scenario's noise.
//
// Scoring against it (compare_to_oracle), over the scans emitted by both the estimator and the
// oracle and inside the truth's time span:
//   - per-axis RMSE ratio and the ratio of the RMSE of the error norm |v_est - v_true|;
//   - catastrophic rate: scans whose error norm exceeds both `catastrophic_abs` (0.3 m/s) and
//     `catastrophic_factor` (5) times the oracle's error on that scan;
//   - mean NEES, e^T P^-1 e, from the estimate's sigmas (the estimates file holds the diagonal of
//     P only, so P is taken diagonal), against the degrees of freedom (2 in 2-D, 3 in 3-D).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rave/io/estimates_csv.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/scan.hpp"

namespace rave {

// LS on the static detections of `scan` (2-D when every z is 0, as the pipeline decides), with
// the covariance s^2 (A^T A)^-1, s^2 the residual variance. `failed` with a reason when the scan
// has no labels or too few static detections to fit and estimate s.
ScanEstimate oracle_estimate(const Scan& scan);

struct OracleOptions {
  double catastrophic_abs = 0.3;     // [m/s]
  double catastrophic_factor = 5.0;  // x the oracle's error on the same scan
};

// Throws std::invalid_argument naming the bad field.
void validate(const OracleOptions& options);

struct OracleComparison {
  std::size_t paired = 0;  // scans scored (emitted by both, inside the truth's span)
  bool vz_observable = true;
  Eigen::Vector3d rmse = Eigen::Vector3d::Constant(NAN);         // estimator, per axis
  Eigen::Vector3d oracle_rmse = Eigen::Vector3d::Constant(NAN);  // oracle, same scans
  Eigen::Vector3d axis_ratio = Eigen::Vector3d::Constant(NAN);   // NaN for vz in 2-D
  double norm_rmse = NAN, oracle_norm_rmse = NAN, norm_ratio = NAN;
  std::size_t catastrophic = 0;
  double catastrophic_rate = NAN;  // catastrophic / paired
  int dof = 3;
  std::size_t nees_scans = 0;  // paired scans with finite sigmas
  double mean_nees = NAN, oracle_mean_nees = NAN;
};

OracleComparison compare_to_oracle(std::span<const io::EstimateRow> estimates,
                                   std::span<const io::EstimateRow> oracle,
                                   std::span<const TruthSample> truth,
                                   const OracleOptions& options = {});

std::string format_oracle_table(const OracleComparison& comparison);
// `summary_json` is format_summary_json's object; returns it with an "oracle" member added.
std::string append_oracle_json(std::string summary_json, const OracleComparison& comparison);

}  // namespace rave
