// The oracle of a labelled scan and the scoring against it (rave/eval/oracle.hpp).
#include "rave/eval/oracle.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "rave/eval.hpp"
#include "rave/io/number_format.hpp"

namespace rave {

namespace {

bool is_planar(const Scan& scan) {
  return std::all_of(scan.z.begin(), scan.z.end(), [](double z) { return z == 0.0; });
}

ScanEstimate failed_oracle(ScanEstimate e, std::string reason) {
  e.status = EstimateStatus::failed;
  e.failure = std::move(reason);
  return e;
}

}  // namespace

ScanEstimate oracle_estimate(const Scan& scan) {
  ScanEstimate e;
  e.stamp = scan.stamp;
  e.points = static_cast<uint32_t>(scan.size());
  e.gated = e.points;
  e.dimensions = is_planar(scan) ? 2 : 3;
  if (!scan.has_labels()) return failed_oracle(e, "oracle: the scan has no static/moving labels");
  const int p = e.dimensions;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double doppler_sq = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.label[i] != 1) continue;
    Eigen::Vector3d r(scan.x[i], scan.y[i], p == 3 ? scan.z[i] : 0.0);
    const double range = r.norm();
    if (!(range > 0.0)) continue;
    r /= range;
    normal += r * r.transpose();
    rhs -= r * scan.doppler[i];  // doppler = -r.v
    doppler_sq += scan.doppler[i] * scan.doppler[i];
    ++e.inliers;
  }
  if (e.inliers < static_cast<uint32_t>(p) + 1) {
    return failed_oracle(e, "oracle: " + std::to_string(e.inliers) +
                                " static detections, expected >= " + std::to_string(p + 1));
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal.topLeftCorner(p, p));
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) {
    return failed_oracle(e, "oracle: the static detections do not constrain every axis");
  }
  const Eigen::VectorXd v = ldlt.solve(rhs.head(p));
  // Residual sum of squares from the normal equations: sum (d + r.v)^2 = d.d - v^T A v.
  const double rss = std::max(0.0, doppler_sq - v.dot(normal.topLeftCorner(p, p) * v));
  const double variance = rss / static_cast<double>(e.inliers - static_cast<uint32_t>(p));
  e.velocity.setZero();
  e.velocity.head(p) = v;
  e.covariance.setConstant(NAN);
  e.covariance.topLeftCorner(p, p) = variance * ldlt.solve(Eigen::MatrixXd::Identity(p, p));
  if (p == 2) e.covariance(2, 2) = NAN;
  e.status = EstimateStatus::ok;
  e.inlier_mask.assign(scan.size(), 0);
  for (std::size_t i = 0; i < scan.size(); ++i) e.inlier_mask[i] = scan.label[i] == 1 ? 1 : 0;
  return e;
}

void validate(const OracleOptions& options) {
  if (!(options.catastrophic_abs >= 0.0)) {
    throw std::invalid_argument("OracleOptions::catastrophic_abs: expected >= 0");
  }
  if (!(options.catastrophic_factor >= 1.0)) {
    throw std::invalid_argument("OracleOptions::catastrophic_factor: expected >= 1");
  }
}

namespace {

bool emitted(const io::EstimateRow& row) { return is_emitted(row.status); }

const io::EstimateRow* oracle_at(std::span<const io::EstimateRow> oracle, double stamp) {
  const auto it = std::lower_bound(oracle.begin(), oracle.end(), stamp - 1e-7,
                                   [](const io::EstimateRow& r, double s) { return r.stamp < s; });
  if (it == oracle.end() || std::abs(it->stamp - stamp) > 1e-7) return nullptr;
  return &*it;
}

// e^T P^-1 e over the observable axes with P = diag(sigma^2); nullopt when a sigma is missing.
std::optional<double> nees(const Eigen::Vector3d& error, const Eigen::Vector3d& sigma, int axes) {
  double sum = 0.0;
  for (int k = 0; k < axes; ++k) {
    if (!(sigma(k) > 0.0) || !std::isfinite(sigma(k))) return std::nullopt;
    sum += error(k) * error(k) / (sigma(k) * sigma(k));
  }
  return sum;
}

struct Sums {
  Eigen::Vector3d sq = Eigen::Vector3d::Zero(), oracle_sq = Eigen::Vector3d::Zero();
  double norm_sq = 0.0, oracle_norm_sq = 0.0, nees = 0.0, oracle_nees = 0.0;
  std::size_t oracle_nees_scans = 0;
};

void finish(OracleComparison& c, const Sums& s) {
  if (c.paired == 0) return;
  const double n = static_cast<double>(c.paired);
  c.rmse = (s.sq / n).cwiseSqrt();
  c.oracle_rmse = (s.oracle_sq / n).cwiseSqrt();
  c.axis_ratio = c.rmse.cwiseQuotient(c.oracle_rmse);
  if (!c.vz_observable) c.rmse.z() = c.oracle_rmse.z() = c.axis_ratio.z() = NAN;
  c.norm_rmse = std::sqrt(s.norm_sq / n);
  c.oracle_norm_rmse = std::sqrt(s.oracle_norm_sq / n);
  c.norm_ratio = c.norm_rmse / c.oracle_norm_rmse;
  c.catastrophic_rate = static_cast<double>(c.catastrophic) / n;
  if (c.nees_scans > 0) c.mean_nees = s.nees / static_cast<double>(c.nees_scans);
  if (s.oracle_nees_scans > 0)
    c.oracle_mean_nees = s.oracle_nees / static_cast<double>(s.oracle_nees_scans);
}

}  // namespace

OracleComparison compare_to_oracle(std::span<const io::EstimateRow> estimates,
                                   std::span<const io::EstimateRow> oracle,
                                   std::span<const TruthSample> truth,
                                   const OracleOptions& options) {
  validate(options);
  OracleComparison c;
  c.vz_observable = std::any_of(estimates.begin(), estimates.end(), [](const io::EstimateRow& r) {
    return emitted(r) && r.vz_observable;
  });
  c.dof = c.vz_observable ? 3 : 2;
  Sums s;
  for (const io::EstimateRow& row : estimates) {
    if (!emitted(row)) continue;
    const io::EstimateRow* reference = oracle_at(oracle, row.stamp);
    const auto t = interpolate_truth(truth, row.stamp);
    if (reference == nullptr || !emitted(*reference) || !t) continue;
    ++c.paired;
    Eigen::Vector3d error = row.velocity - *t, oracle_error = reference->velocity - *t;
    if (!c.vz_observable) error.z() = oracle_error.z() = 0.0;
    s.sq += error.cwiseAbs2();
    s.oracle_sq += oracle_error.cwiseAbs2();
    s.norm_sq += error.squaredNorm();
    s.oracle_norm_sq += oracle_error.squaredNorm();
    if (error.norm() > options.catastrophic_abs &&
        error.norm() > options.catastrophic_factor * oracle_error.norm()) {
      ++c.catastrophic;
    }
    if (const auto value = nees(error, row.sigma, c.dof)) {
      s.nees += *value;
      ++c.nees_scans;
    }
    if (const auto value = nees(oracle_error, reference->sigma, c.dof)) {
      s.oracle_nees += *value;
      ++s.oracle_nees_scans;
    }
  }
  finish(c, s);
  return c;
}

namespace {

// Missing values follow the one rule of rave/io/number_format.hpp.
using io::json_number;
using io::text_number;

}  // namespace

std::string format_oracle_table(const OracleComparison& c) {
  const Eigen::Vector3d& r = c.axis_ratio;
  char text[512];
  std::snprintf(
      text, sizeof text,
      "oracle ratio  vx %s  vy %s  vz %s  |e| %s  (RMSE |e| %s vs oracle %s m/s, %zu scans)\n"
      "catastrophic %s %% (%zu scans: |e| > 0.3 m/s and > 5x the oracle's)\n"
      "mean NEES %s (dof %d, %zu scans; oracle %s)\n",
      text_number(r.x(), "%.3f").c_str(), text_number(r.y(), "%.3f").c_str(),
      text_number(r.z(), "%.3f").c_str(), text_number(c.norm_ratio, "%.3f").c_str(),
      text_number(c.norm_rmse, "%.4f").c_str(), text_number(c.oracle_norm_rmse, "%.4f").c_str(),
      c.paired, text_number(100.0 * c.catastrophic_rate, "%.2f").c_str(), c.catastrophic,
      text_number(c.mean_nees, "%.2f").c_str(), c.dof, c.nees_scans,
      text_number(c.oracle_mean_nees, "%.2f").c_str());
  return text;
}

std::string append_oracle_json(std::string summary_json, const OracleComparison& c) {
  const Eigen::Vector3d& r = c.axis_ratio;
  const std::string oracle =
      ", \"oracle\": {\"paired\": " + std::to_string(c.paired) +
      ", \"ratio\": {\"vx\": " + json_number(r.x()) + ", \"vy\": " + json_number(r.y()) +
      ", \"vz\": " + json_number(r.z()) + ", \"norm\": " + json_number(c.norm_ratio) +
      "}, \"norm_rmse\": " + json_number(c.norm_rmse) +
      ", \"oracle_norm_rmse\": " + json_number(c.oracle_norm_rmse) +
      ", \"catastrophic\": " + std::to_string(c.catastrophic) +
      ", \"catastrophic_rate\": " + json_number(c.catastrophic_rate) +
      ", \"dof\": " + std::to_string(c.dof) + ", \"nees_scans\": " + std::to_string(c.nees_scans) +
      ", \"mean_nees\": " + json_number(c.mean_nees) +
      ", \"oracle_mean_nees\": " + json_number(c.oracle_mean_nees) + "}";
  return append_json_members(std::move(summary_json), oracle);
}

}  // namespace rave
