// Per-detection noise scales (rave/pipeline/noise_model.hpp).
#include "rave/pipeline/noise_model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "rave/eval/statistics.hpp"  // upper_median

namespace rave {

namespace {

double median_abs(const std::vector<double>& values) {
  std::vector<double> a(values.size());
  std::transform(values.begin(), values.end(), a.begin(), [](double d) { return std::abs(d); });
  return a.empty() ? 0.0 : upper_median(a);
}

// a_i and b_i of NoiseEstimator: the residual's sensitivity to azimuth and elevation at v,
// squared. With r = (x, y, z), q = x^2 + y^2 and R^2 = q + z^2, the unit direction's derivatives
// give (v . du/d az)^2 = (x vy - y vx)^2 / R^2 and (v . du/d el)^2 = (q vz - z (x vx + y vy))^2 /
// (R^2 q): no square root, no hypot (this runs for every detection of every scan, twice).
Eigen::Vector2d angular_terms(double x, double y, double z, const Eigen::Vector3d& v) {
  const double q = x * x + y * y;
  const double range2 = q + z * z;
  const double along_azimuth = x * v.y() - y * v.x();
  // At the zenith (q = 0) azimuth is undefined and dr/d el is any horizontal unit vector: take
  // its largest effect.
  if (!(q > 1e-18 * range2)) return {0.0, v.head<2>().squaredNorm()};
  const double along_elevation = q * v.z() - z * (x * v.x() + y * v.y());
  return {along_azimuth * along_azimuth / range2, along_elevation * along_elevation / (range2 * q)};
}

constexpr double kDegree = std::numbers::pi / 180.0;

}  // namespace

void noise_scales(const Scan& scan, const NoiseOptions& options,
                  const std::optional<Eigen::Vector3d>& v, std::vector<double>& scale) {
  const double doppler_variance = options.sigma_doppler * options.sigma_doppler;
  const double az2 = std::pow(options.sigma_azimuth_deg * kDegree, 2);
  const double el2 = std::pow(options.sigma_elevation_deg * kDegree, 2);
  const std::size_t n = scan.size();
  scale.resize(n);
  if (!v) {
    const double speed = median_abs(scan.doppler);
    const double s = std::sqrt(doppler_variance + (az2 + el2) * speed * speed);
    std::fill(scale.begin(), scale.end(), std::max(s, options.min_scale));
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d ab = angular_terms(scan.x[i], scan.y[i], scan.z[i], *v);
    scale[i] =
        std::max(std::sqrt(doppler_variance + az2 * ab.x() + el2 * ab.y()), options.min_scale);
  }
}

NoiseEstimator::NoiseEstimator(const NoiseOptions& start) : start_(start), current_(start) {
  start_variances_ = {start.sigma_doppler * start.sigma_doppler,
                      std::pow(start.sigma_azimuth_deg * kDegree, 2),
                      std::pow(start.sigma_elevation_deg * kDegree, 2)};
}

void NoiseEstimator::update(const Scan& scan, BorrowedArray<uint8_t> inlier,
                            const Eigen::Vector3d& v, const std::vector<double>& scale, int dims) {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  std::size_t used = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) used += inlier[i] != 0 ? 1 : 0;
  if (used <= static_cast<std::size_t>(dims) + 1) return;
  const double dof_correction = 1.0 - static_cast<double>(dims) / static_cast<double>(used);
  const bool median_level = start_.level == NoiseLevel::median;
  rows_.clear();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (inlier[i] == 0) continue;
    const Eigen::Vector3d r(scan.x[i], scan.y[i], scan.z[i]);
    const double e = scan.doppler[i] + r.normalized().dot(v);
    const Eigen::Vector2d ab = angular_terms(scan.x[i], scan.y[i], scan.z[i], v);
    const Eigen::Vector3d row(1.0, ab.x(), ab.y());
    const double variance = scale[i] * scale[i];
    const double weight = 1.0 / (variance * variance);
    const double square = e * e / dof_correction;
    information.noalias() += weight * row * row.transpose();
    moment += weight * row * square;
    if (median_level) rows_.push_back({square, ab.x(), ab.y()});
  }
  const double keep = 1.0 - 1.0 / start_.memory_scans;
  if (!seeded_) {
    // The start as pseudo-observations: one memory's worth of scans like this one, at the start.
    const Eigen::Matrix3d prior = start_.memory_scans * information.diagonal().asDiagonal();
    information_ = prior;
    moment_ = prior * start_variances_;
    seeded_ = true;
  }
  information_ = keep * information_ + information;
  moment_ = keep * moment_ + moment;
  // The start keeps an unobserved axis (no elevation in 2-D) where it was.
  Eigen::Matrix3d regularised = information_;
  for (int k = 0; k < 3; ++k) regularised(k, k) += 1e-9 * information_.trace() + 1e-300;
  const Eigen::Vector3d floor = 0.25 * start_variances_, ceiling = 16.0 * start_variances_;
  Eigen::Vector3d variances = regularised.ldlt()
                                  .solve(moment_ + 1e-9 * information_.trace() * start_variances_)
                                  .cwiseMax(floor)
                                  .cwiseMin(ceiling);
  if (median_level) {
    core_.clear();
    for (const Eigen::Vector3d& row : rows_) {
      core_.push_back(row(0) / (variances(0) + variances(1) * row(1) + variances(2) * row(2)));
    }
    // The median of chi-square with one degree of freedom.
    constexpr double kChiSquare1Median = 0.4549364;
    level_ = keep * level_ + (1.0 - keep) * (upper_median(core_) / kChiSquare1Median);
    variances = (variances * level_).cwiseMax(floor).cwiseMin(ceiling);
  }
  current_.sigma_doppler = std::sqrt(std::max(variances(0), 1e-12));
  current_.sigma_azimuth_deg = std::sqrt(variances(1)) / kDegree;
  current_.sigma_elevation_deg = std::sqrt(variances(2)) / kDegree;
}

}  // namespace rave
