#include "rave/motion/body_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rave/sdk/random.hpp"

namespace rave::motion {
namespace {

Solution state(double vx, double vy, double wz) {
  Solution x(3);
  x << vx, vy, wz;
  return x;
}

SolutionCovariance diagonal(double speed_sigma, double yaw_sigma) {
  SolutionCovariance p = SolutionCovariance::Zero(3, 3);
  p(0, 0) = p(1, 1) = speed_sigma * speed_sigma;
  p(2, 2) = yaw_sigma * yaw_sigma;
  return p;
}

TEST(BodyFilter, NoPredictionBeforeTheFirstMeasurement) {
  BodyFilter filter(BodyAxes::planar);
  EXPECT_FALSE(filter.predict(0.0).has_value());
  filter.step(0.0, nullptr, nullptr);
  const auto out = filter.finish();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].status, BodyStatus::failed);
}

TEST(BodyFilter, SmootherAveragesTheNoise) {
  // Measurements of a constant motion with 0.1 m/s and 0.02 rad/s noise, 50 Hz for 4 s.
  BodyFilter filter(BodyAxes::planar);
  const SolutionCovariance r = diagonal(0.1, 0.02);
  sdk::SplitMix64 rng(7);
  for (int k = 0; k < 200; ++k) {
    const double ex = rng.normal(), ey = rng.normal(), ew = rng.normal();
    const Solution z = state(8.0 + 0.1 * ex, 0.1 * ey, 0.1 + 0.02 * ew);
    EXPECT_TRUE(filter.step(0.02 * k, &z, &r, 2, 3));
  }
  double yaw_error = 0.0;
  const auto out = filter.finish();
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].status, BodyStatus::ok);
    // Away from the ends, where the smoother has measurements on both sides.
    if (k >= 10 && k + 10 < out.size()) {
      yaw_error = std::max(yaw_error, std::abs(out[k].motion.angular.z() - 0.1));
    }
  }
  // Raw measurements reach 3 sigma = 0.06 rad/s; the smoothed yaw rate stays within half that.
  EXPECT_LT(yaw_error, 0.03);
  EXPECT_EQ(out[10].radars, 2u);
  EXPECT_EQ(out[10].measurements, 3u);
}

TEST(BodyFilter, GateRefusesAContradictingMeasurementOnceDetermined) {
  BodyFilter filter(BodyAxes::planar);
  const SolutionCovariance r = diagonal(0.05, 0.01);
  const Solution good = state(8.0, 0.0, 0.1);
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(filter.step(0.02 * k, &good, &r));
  const Solution wrong = state(3.0, 1.0, 0.1);  // a side radar full of movers
  EXPECT_FALSE(filter.step(0.4, &wrong, &r));
  const auto prediction = filter.predict(0.42);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_NEAR(prediction->state(0), 8.0, 1e-6);
  EXPECT_EQ(filter.finish().back().status, BodyStatus::predicted);
}

// Two radars' rows of one step, one update each, end where one update of the stacked rows
// does: the sequential Kalman update of independent measurements is the batch update. And a
// step with rows only is reported as the caller counted it.
TEST(BodyFilter, RowMeasurementsOneByOneEqualTheirStackedUpdate) {
  Eigen::MatrixXd left(2, 3), right(2, 3);
  left << 1.0, 0.0, -0.8, 0.0, 1.0, 3.5;  // a radar's velocity Jacobian (no mounting yaw)
  right << 0.0, -1.0, 0.5, 1.0, 0.0, 1.2;
  const Eigen::Vector3d truth(6.0, 0.2, 0.15);
  const Eigen::Vector2d z_left = left * truth + Eigen::Vector2d(0.03, -0.02);
  const Eigen::Vector2d z_right = right * truth + Eigen::Vector2d(-0.01, 0.04);
  const Eigen::Matrix2d r = 0.05 * 0.05 * Eigen::Matrix2d::Identity();
  Eigen::MatrixXd stacked(4, 3);
  stacked << left, right;
  Eigen::VectorXd z(4);
  z << z_left, z_right;
  const Eigen::MatrixXd r_stacked = 0.05 * 0.05 * Eigen::MatrixXd::Identity(4, 4);
  BodyFilter one_by_one(BodyAxes::planar), batch(BodyAxes::planar);
  for (int k = 0; k < 5; ++k) {
    one_by_one.begin_step(0.05 * k);
    ASSERT_TRUE(one_by_one.measure(left, z_left, r));
    ASSERT_TRUE(one_by_one.measure(right, z_right, r));
    one_by_one.end_step(2, 2);
    batch.begin_step(0.05 * k);
    ASSERT_TRUE(batch.measure(stacked, z, r_stacked));
    batch.end_step(2, 2);
  }
  const auto a = one_by_one.finish(), b = batch.finish();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].status, BodyStatus::ok);
    EXPECT_EQ(a[k].radars, 2u);
    EXPECT_LT((planar_motion(a[k]) - planar_motion(b[k])).norm(), 1e-9) << k;
    for (const int i : {0, 1, 5}) {  // vx, vy, wz: a planar estimate leaves the rest NaN
      for (const int j : {0, 1, 5}) {
        EXPECT_NEAR(a[k].covariance(i, j), b[k].covariance(i, j), 1e-12) << k;
      }
    }
    EXPECT_LT((planar_motion(a[k]) - truth).norm(), 0.05) << k;
  }
  // Once determined, a radar's rows far from the state are refused and change nothing.
  one_by_one.begin_step(0.3);
  EXPECT_FALSE(one_by_one.measure(left, z_left + Eigen::Vector2d(2.0, 0.0), r));
  one_by_one.end_step(1, 1);
  EXPECT_EQ(one_by_one.finish().back().status, BodyStatus::predicted);
}

// The log-likelihood grows by log N(innovation; 0, S) per measurement of a determined state,
// S = H P H^T + R from the prediction; a measurement beyond the gate counts as one on it, and
// before the state is determined nothing counts.
TEST(BodyFilter, LogLikelihoodIsTheInnovationsGaussianDensityCappedAtTheGate) {
  BodyFilterOptions options;
  options.gate = 9.0;
  BodyFilter filter(BodyAxes::planar, options);
  const SolutionCovariance r = diagonal(0.05, 0.01);
  const Solution first = state(8.0, 0.0, 0.1);
  ASSERT_TRUE(filter.step(0.0, &first, &r));
  EXPECT_EQ(filter.log_likelihood(), 0.0);  // the first step met no determined prediction
  EXPECT_EQ(filter.likelihood_measurements(), 0u);

  Eigen::MatrixXd h(2, 3);
  h << 1.0, 0.0, -0.8, 0.0, 1.0, 3.5;
  const Eigen::Vector2d z(8.1, 0.4);
  const Eigen::Matrix2d rz = 0.04 * 0.04 * Eigen::Matrix2d::Identity();
  const auto log_density = [&](double stamp, const Eigen::Vector2d& zz, double* distance) {
    const BodyPrediction p = *filter.predict(stamp);
    const Eigen::Matrix2d s = h * p.covariance * h.transpose() + rz;
    const Eigen::Vector2d e = zz - h * p.state;
    *distance = e.dot(s.inverse() * e);
    return -0.5 * (std::min(*distance, 9.0) + std::log(s.determinant()) +
                   2.0 * std::log(2.0 * std::numbers::pi));
  };
  double distance = 0.0;
  const double expected = log_density(0.05, z, &distance);
  ASSERT_LT(distance, 9.0);
  filter.begin_step(0.05);
  ASSERT_TRUE(filter.measure(h, z, rz));
  filter.end_step(1, 1);
  EXPECT_NEAR(filter.log_likelihood(), expected, 1e-9);
  EXPECT_EQ(filter.likelihood_measurements(), 1u);

  const Eigen::Vector2d far = z + Eigen::Vector2d(3.0, 0.0);
  const double capped = log_density(0.1, far, &distance);
  ASSERT_GT(distance, 9.0);
  filter.begin_step(0.1);
  EXPECT_FALSE(filter.measure(h, far, rz));
  filter.end_step(0, 0);
  EXPECT_NEAR(filter.log_likelihood(), expected + capped, 1e-9);
  EXPECT_EQ(filter.likelihood_measurements(), 2u);
}

// A measurement of a shape the filter cannot take is refused, not read past its end.
TEST(BodyFilter, MeasureRefusesAWrongShapeAndACallBeforeAStep) {
  BodyFilter filter(BodyAxes::planar);
  const Eigen::MatrixXd h = Eigen::MatrixXd::Ones(2, 3);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(2);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(filter.measure(h, z, r), std::logic_error);
  EXPECT_THROW(filter.end_step(0, 0), std::logic_error);
  filter.begin_step(0.0);
  EXPECT_THROW(filter.measure(Eigen::MatrixXd::Ones(2, 6), z, r), std::invalid_argument);
  EXPECT_THROW(filter.measure(h, Eigen::VectorXd::Zero(3), r), std::invalid_argument);
  EXPECT_THROW(filter.measure(h, z, Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);
  EXPECT_THROW(filter.measure(Eigen::MatrixXd::Ones(7, 3), Eigen::VectorXd::Zero(7),
                              Eigen::MatrixXd::Identity(7, 7)),
               std::invalid_argument);
  try {
    filter.measure(Eigen::MatrixXd::Ones(7, 3), Eigen::VectorXd::Zero(7),
                   Eigen::MatrixXd::Identity(7, 7));
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "body filter: measure(): expected h of 1 to 6 rows and 3 columns, z and r of "
                 "its rows; found h 7x3, z 7, r 7x7");
  }
  EXPECT_TRUE(filter.measure(h, z, r));  // the refused calls left the step usable
  filter.end_step(1, 1);
}

TEST(BodyFilter, RestartsAfterAGap) {
  BodyFilterOptions options;
  options.max_gap = 0.5;
  BodyFilter filter(BodyAxes::planar, options);
  const SolutionCovariance r = diagonal(0.05, 0.01);
  const Solution first = state(8.0, 0.0, 0.1), later = state(2.0, 0.0, -0.2);
  for (int k = 0; k < 10; ++k) filter.step(0.02 * k, &first, &r);
  EXPECT_FALSE(filter.predict(1.5).has_value());
  EXPECT_TRUE(filter.step(1.5, &later, &r));  // not gated against the stale state
  const auto out = filter.finish();
  EXPECT_NEAR(out.back().motion.linear.x(), 2.0, 0.01);
  EXPECT_NEAR(out[5].motion.linear.x(), 8.0, 0.01);  // not smoothed across the restart
}

TEST(BodyFilter, RateIsTheSlopeOfTheState) {
  BodyFilter filter(BodyAxes::planar);
  const SolutionCovariance r = diagonal(0.001, 0.0001);
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.02 * k;
    const Solution z = state(5.0 + 2.0 * t, 0.0, 0.1 - 0.5 * t);  // 2 m/s^2, -0.5 rad/s^2
    filter.step(t, &z, &r);
  }
  const auto prediction = filter.predict(0.62);
  ASSERT_TRUE(prediction.has_value());
  EXPECT_NEAR(prediction->rate(0), 2.0, 0.1);
  EXPECT_NEAR(prediction->rate(2), -0.5, 0.05);
}

TEST(BodyFilter, NoSlipPullsTheLateralVelocityToZero) {
  BodyFilterOptions options;
  options.lateral_sigma = 0.01;
  BodyFilter with(BodyAxes::planar, options), without(BodyAxes::planar);
  const SolutionCovariance r = diagonal(0.1, 0.01);
  const Solution z = state(8.0, 0.2, 0.1);  // 0.2 m/s of apparent slip
  for (int k = 0; k < 20; ++k) {
    with.step(0.02 * k, &z, &r);
    without.step(0.02 * k, &z, &r);
  }
  EXPECT_NEAR(without.finish().back().motion.linear.y(), 0.2, 1e-3);
  // R = 0.1^2 against 0.01^2 per step: the no-slip measurement dominates.
  EXPECT_LT(std::abs(with.finish().back().motion.linear.y()), 0.01);
  EXPECT_NEAR(with.finish().back().motion.linear.x(), 8.0, 1e-3);
}

// A gyro's yaw rate after each accepted step: with 0.002 rad/s against the measurements' 0.05
// it dominates wz, leaves vx alone, and a step whose measurement was refused takes none.
TEST(BodyFilter, AGyroPullsTheYawRateToItsRate) {
  BodyFilter filter(BodyAxes::planar);
  const SolutionCovariance r = diagonal(0.1, 0.05);
  const Solution z = state(8.0, 0.0, 0.3);  // the measurements' yaw rate 0.1 rad/s too high
  for (int k = 0; k < 20; ++k) {
    filter.step(0.02 * k, &z, &r);
    filter.measure_yaw_rate(0.2, 0.002);
  }
  const auto out = filter.finish();
  EXPECT_NEAR(out.back().motion.angular.z(), 0.2, 0.002);
  EXPECT_NEAR(out.back().motion.linear.x(), 8.0, 1e-3);
  EXPECT_LT(out.back().covariance(5, 5), 0.002 * 0.002);

  const Solution far = state(30.0, 0.0, 0.2);  // refused by the gate
  EXPECT_FALSE(filter.step(0.4, &far, &r));
  filter.measure_yaw_rate(5.0, 0.002);  // not taken: that step kept the prediction
  EXPECT_NEAR(filter.finish().back().motion.angular.z(), 0.2, 0.002);
}

TEST(BodyFilter, FullAxesReportTheSixVector) {
  BodyFilter filter(BodyAxes::full);
  Solution z(6);
  z << 5, 0.1, 0.2, 0.01, -0.02, 0.3;
  const SolutionCovariance r = 1e-4 * SolutionCovariance::Identity(6, 6);
  for (int k = 0; k < 5; ++k) filter.step(0.02 * k, &z, &r);
  const BodyEstimate e = filter.finish().back();
  EXPECT_FALSE(e.planar);
  EXPECT_NEAR(e.motion.linear.z(), 0.2, 1e-3);
  EXPECT_NEAR(e.motion.angular.y(), -0.02, 1e-3);
  EXPECT_TRUE(e.covariance.allFinite());
}

TEST(BodyFilter, RefusesBadOptions) {
  BodyFilterOptions options;
  options.acceleration_sigma = 0.0;
  EXPECT_THROW(BodyFilter(BodyAxes::planar, options), std::invalid_argument);
  options = {};
  options.gate = -1.0;
  EXPECT_THROW(BodyFilter(BodyAxes::planar, options), std::invalid_argument);
}

}  // namespace
}  // namespace rave::motion
