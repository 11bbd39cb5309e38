#include "rave/pipeline/noise_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rave {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

Scan one_detection(double azimuth, double elevation, double range = 10.0) {
  Scan scan;
  scan.x = {range * std::cos(elevation) * std::cos(azimuth)};
  scan.y = {range * std::cos(elevation) * std::sin(azimuth)};
  scan.z = {range * std::sin(elevation)};
  scan.doppler = {0.0};
  return scan;
}

// The residual's change when the direction moves by d(az) or d(el): e = doppler + r . v.
double residual(double azimuth, double elevation, const Eigen::Vector3d& v) {
  const Eigen::Vector3d r(std::cos(elevation) * std::cos(azimuth),
                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return r.dot(v);
}

TEST(NoiseModel, AtRestOnlyTheDopplerNoiseIsLeft) {
  NoiseOptions o{
      .enabled = true, .sigma_doppler = 0.07, .sigma_azimuth_deg = 2.0, .sigma_elevation_deg = 3.0};
  std::vector<double> s;
  noise_scales(one_detection(0.4, 0.2), o, Eigen::Vector3d::Zero(), s);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0], 0.07, 1e-15);
}

// The first-order variance equals the numerical derivative of the residual with respect to the
// angles, for a set of directions and velocities.
TEST(NoiseModel, MatchesTheNumericalDerivativeOfTheResidual) {
  const NoiseOptions o{
      .enabled = true, .sigma_doppler = 0.05, .sigma_azimuth_deg = 1.5, .sigma_elevation_deg = 2.5};
  const double h = 1e-6;
  for (double az : {-1.0, -0.3, 0.0, 0.7, 1.2}) {
    for (double el : {-0.4, 0.0, 0.25}) {
      for (const Eigen::Vector3d& v : {Eigen::Vector3d(14, 0, 0), Eigen::Vector3d(3, -2, 0.5)}) {
        const double de_daz = (residual(az + h, el, v) - residual(az - h, el, v)) / (2 * h);
        const double de_del = (residual(az, el + h, v) - residual(az, el - h, v)) / (2 * h);
        const double expected = std::sqrt(0.05 * 0.05 + std::pow(1.5 * kDegree * de_daz, 2) +
                                          std::pow(2.5 * kDegree * de_del, 2));
        std::vector<double> s;
        noise_scales(one_detection(az, el), o, v, s);
        EXPECT_NEAR(s[0], expected, 1e-8) << "az " << az << " el " << el;
      }
    }
  }
}

TEST(NoiseModel, GrowsWithSpeedAcrossTheLineOfSight) {
  const NoiseOptions o{
      .enabled = true, .sigma_doppler = 0.1, .sigma_azimuth_deg = 1.0, .sigma_elevation_deg = 1.0};
  std::vector<double> s;
  // Sideways at 14 m/s: 1 degree of azimuth is 0.24 m/s of residual.
  noise_scales(one_detection(std::numbers::pi / 2, 0.0), o, Eigen::Vector3d(14, 0, 0), s);
  EXPECT_NEAR(s[0], std::hypot(0.1, 14 * kDegree), 1e-12);
  // Straight ahead the angle does not change the residual to first order.
  noise_scales(one_detection(0.0, 0.0), o, Eigen::Vector3d(14, 0, 0), s);
  EXPECT_NEAR(s[0], 0.1, 1e-12);
}

// min_scale is a floor, not an addition: a scale above it is left as it is, with or without a
// velocity.
TEST(NoiseModel, NoScaleIsBelowTheFloor) {
  NoiseOptions o{
      .enabled = true, .sigma_doppler = 0.04, .sigma_azimuth_deg = 1.0, .sigma_elevation_deg = 1.0};
  o.min_scale = 0.07;
  Scan scan = one_detection(0.0, 0.0);
  scan.x = {10, 0};
  scan.y = {0, 10};
  scan.z = {0, 0};
  scan.doppler = {-14, 0};
  std::vector<double> s;
  // Ahead of a car at 14 m/s only sigma_d is left (0.04, floored to 0.07); sideways the angular
  // term (0.24 m/s) is above the floor.
  noise_scales(scan, o, Eigen::Vector3d(14, 0, 0), s);
  EXPECT_DOUBLE_EQ(s[0], 0.07);
  EXPECT_NEAR(s[1], std::hypot(0.04, 14 * kDegree), 1e-12);
  o.min_scale = 0.5;
  noise_scales(scan, o, std::nullopt, s);
  EXPECT_DOUBLE_EQ(s[0], 0.5);
  EXPECT_DOUBLE_EQ(s[1], 0.5);
}

TEST(NoiseModel, WithoutAVelocityTheBandIsTheWidestForTheMedianSpeed) {
  const NoiseOptions o{
      .enabled = true, .sigma_doppler = 0.1, .sigma_azimuth_deg = 1.0, .sigma_elevation_deg = 2.0};
  Scan scan = one_detection(0.0, 0.0);
  scan.x = {1, 2, 3};
  scan.y = {0, 1, 0};
  scan.z = {0, 0, 1};
  scan.doppler = {-5, 6, -7};
  std::vector<double> s;
  noise_scales(scan, o, std::nullopt, s);
  const double expected = std::sqrt(0.01 + (std::pow(kDegree, 2) + std::pow(2 * kDegree, 2)) * 36);
  ASSERT_EQ(s.size(), 3u);
  for (double si : s) EXPECT_NEAR(si, expected, 1e-12);
}

// A 2-D scan of `n` static detections spread over +-60 deg at velocity v, each Doppler off the
// model by `residual` (alternating sign).
Scan planar_scan(int n, const Eigen::Vector3d& v, double residual) {
  Scan scan;
  for (int i = 0; i < n; ++i) {
    const double az = (-60.0 + 120.0 * i / (n - 1)) * kDegree;
    const Eigen::Vector3d r(std::cos(az), std::sin(az), 0.0);
    scan.x.push_back(20.0 * r.x());
    scan.y.push_back(20.0 * r.y());
    scan.z.push_back(0.0);
    scan.doppler.push_back(-r.dot(v) + (i % 2 == 0 ? residual : -residual));
  }
  return scan;
}

// Each learnt sigma stays within [1/2, 4] x its start, whatever the residuals say: residuals of
// zero would drive sigma_d to nothing (the band of the detections the angular term does not
// reach would vanish), huge ones would open the band to every mover.
TEST(NoiseEstimator, EachSigmaStaysWithinHalfAndFourTimesItsStart) {
  NoiseOptions start;
  start.enabled = true;
  start.estimate = true;
  start.memory_scans = 5.0;
  const Eigen::Vector3d v(0.5, -11.0, 0.0);
  for (double residual : {0.0, 5.0}) {
    NoiseEstimator estimator(start);
    const Scan scan = planar_scan(40, v, residual);
    std::vector<double> scale;
    const std::vector<uint8_t> all(scan.size(), 1);
    for (int k = 0; k < 100; ++k) {
      noise_scales(scan, estimator.current(), v, scale);
      estimator.update(scan, BorrowedArray<uint8_t>(all.data(), all.size()), v, scale, 2);
    }
    const NoiseOptions& learnt = estimator.current();
    // Residuals of one size everywhere are Doppler noise: the angular term is not asked for.
    const double factor = residual == 0.0 ? 0.5 : 4.0;
    EXPECT_NEAR(learnt.sigma_doppler, factor * start.sigma_doppler, 1e-9) << residual;
    EXPECT_NEAR(learnt.sigma_azimuth_deg, 0.5 * start.sigma_azimuth_deg, 1e-9) << residual;
    // No elevation in 2-D: the start stays.
    EXPECT_NEAR(learnt.sigma_elevation_deg, start.sigma_elevation_deg, 1e-9) << residual;
  }
}

// The standard normal quantile, by bisection on erf (precise enough for a test's residuals).
double normal_quantile(double p) {
  double lo = -10.0, hi = 10.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// sigma_d learnt from 2000 scans at rest (no angular term) whose residuals are the n quantiles of
// `core` x N(0, 1), or with tail > 0 every fifth of them +-tail instead (a heavy tail, as the
// recorded radars' residuals have).
double learnt_sigma_d(NoiseLevel level, double core, double tail) {
  NoiseOptions start;
  start.enabled = true;
  start.estimate = true;
  start.sigma_doppler = 0.1;
  start.level = level;
  const int n = 600;  // many, so that the median's rank is close to the quantile's
  const Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Scan scan = planar_scan(n, v, 0.0);
  const int core_count = tail > 0.0 ? n - n / 5 : n;
  for (int i = 0, c = 0; i < n; ++i) {
    const bool in_tail = tail > 0.0 && i % 5 == 4;
    scan.doppler[static_cast<std::size_t>(i)] =
        in_tail ? (i % 2 == 0 ? tail : -tail) : core * normal_quantile((c++ + 0.5) / core_count);
  }
  NoiseEstimator estimator(start);
  std::vector<double> scale;
  const std::vector<uint8_t> all(scan.size(), 1);
  for (int k = 0; k < 2000; ++k) {
    noise_scales(scan, estimator.current(), v, scale);
    estimator.update(scan, BorrowedArray<uint8_t>(all.data(), all.size()), v, scale, 2);
  }
  return estimator.current().sigma_doppler;
}

// Gaussian residuals: both levels learn their sigma. With a fifth of the residuals in a tail at
// 3.75 sigma the mean square says sqrt(0.8 x 0.12^2 + 0.2 x 0.45^2) = 0.23 m/s; the median of
// the squares is then the core's 62.5th percentile of |z|, so the median level says
// 0.12 x 0.887 / 0.674 = 0.158 m/s, near the core. Tolerance 2 %: the fit's degrees of freedom
// (1 / (1 - 2/600)) and the rank of the median among 600 discrete quantiles (0.4 %). The level's
// smoothing follows a regression that is itself converging: after 300 scans (memory 50) the
// tailed median level was still 4 % high, after 2000 it is within the 2 %.
TEST(NoiseEstimator, TheMedianLevelFollowsTheCoreOfAHeavyTailedDistribution) {
  const double gaussian_mean = learnt_sigma_d(NoiseLevel::mean, 0.12, 0.0);
  const double gaussian_median = learnt_sigma_d(NoiseLevel::median, 0.12, 0.0);
  EXPECT_NEAR(gaussian_mean, 0.12, 0.02 * 0.12);
  EXPECT_NEAR(gaussian_median, 0.12, 0.02 * 0.12);
  const double tailed_mean = learnt_sigma_d(NoiseLevel::mean, 0.12, 0.45);
  const double tailed_median = learnt_sigma_d(NoiseLevel::median, 0.12, 0.45);
  EXPECT_NEAR(tailed_mean, std::sqrt(0.8 * 0.12 * 0.12 + 0.2 * 0.45 * 0.45), 0.02 * 0.23);
  const double core_percentile = normal_quantile(0.5 + 0.625 / 2) / normal_quantile(0.75);
  EXPECT_NEAR(tailed_median, 0.12 * core_percentile, 0.02 * 0.158);
}

}  // namespace
}  // namespace rave
