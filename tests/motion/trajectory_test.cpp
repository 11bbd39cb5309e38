#include "rave/eval/trajectory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "rave/error.hpp"
#include "rave/sdk/random.hpp"

namespace rave {
namespace {

using motion::Pose2;
using motion::VehicleSample;

// A straight drive along x at 10 m/s for 30 s, sampled at 10 Hz.
std::vector<VehicleSample> straight_truth() {
  std::vector<VehicleSample> truth;
  for (int k = 0; k <= 300; ++k) truth.push_back({{0.1 * k, 1.0 * k, 0.0, 0.0}, 10.0, 0.0});
  return truth;
}

std::vector<Pose2> poses_of(const std::vector<VehicleSample>& truth) {
  std::vector<Pose2> poses;
  for (const VehicleSample& s : truth) poses.push_back(s.pose);
  return poses;
}

const SegmentError& segment(const TrajectoryScore& s, double length) {
  for (const SegmentError& e : s.rpe) {
    if (e.length == length) return e;
  }
  throw std::logic_error("no segment");
}

TEST(TrajectoryScore, ARigidlyMovedCopyHasNoError) {
  const auto truth = straight_truth();
  auto estimate = poses_of(truth);
  // Rotated by 30 deg and shifted: a different start pose, the same trajectory.
  const double c = std::cos(0.5), s = std::sin(0.5);
  for (Pose2& p : estimate)
    p = {p.stamp, c * p.x - s * p.y + 5.0, s * p.x + c * p.y - 2.0, p.yaw + 0.5};
  const TrajectoryScore score = score_trajectory(estimate, truth);
  EXPECT_EQ(score.scored, 301u);
  EXPECT_NEAR(score.truth_length, 300.0, 1e-9);
  EXPECT_NEAR(score.ate_rmse, 0.0, 1e-9);
  EXPECT_NEAR(score.drift, 0.0, 1e-9);
  for (const SegmentError& e : score.rpe) {
    EXPECT_NEAR(e.t_rel, 0.0, 1e-9);
    EXPECT_NEAR(e.r_rel, 0.0, 1e-9);
  }
  EXPECT_EQ(segment(score, 100.0).segments, 201u);  // starts 0..200 m reach 100 m
}

TEST(TrajectoryScore, AConstantOffsetIsAlignedAwayButNotAConstantLateralShift) {
  const auto truth = straight_truth();
  auto estimate = poses_of(truth);
  for (Pose2& p : estimate) p.y += 3.0;  // constant offset: a translation, aligned away
  EXPECT_NEAR(score_trajectory(estimate, truth).ate_rmse, 0.0, 1e-9);
  EXPECT_NEAR(segment(score_trajectory(estimate, truth), 20.0).t_rel, 0.0, 1e-9);
}

TEST(TrajectoryScore, AScaleErrorOnAStraightLineIsItsTRelAndDrift) {
  const auto truth = straight_truth();
  auto estimate = poses_of(truth);
  for (Pose2& p : estimate) p.x *= 1.02;  // 2 % too fast
  const TrajectoryScore score = score_trajectory(estimate, truth);
  for (const SegmentError& e : score.rpe) {
    // Segments end at the first pose >= L, exactly L here (1 m spacing).
    EXPECT_NEAR(e.t_rel, 2.0, 1e-9) << e.length;
    EXPECT_NEAR(e.r_rel, 0.0, 1e-12);
  }
  EXPECT_NEAR(score.drift, 2.0, 1e-9);
  // ATE after alignment: the errors 0.02 (x - 150) about the centre; RMSE = 0.02 * std(x).
  double sum = 0.0;
  for (int k = 0; k <= 300; ++k) sum += std::pow(0.02 * (k - 150.0), 2);
  EXPECT_NEAR(score.ate_rmse, std::sqrt(sum / 301.0), 1e-9);
}

TEST(TrajectoryScore, AYawDriftGivesItsRRelAndTheLateralError) {
  const auto truth = straight_truth();
  // The estimate turns at 0.001 rad/m while the truth goes straight.
  const double rate = 0.001;
  std::vector<Pose2> estimate;
  for (int k = 0; k <= 300; ++k) {
    const double s = 1.0 * k, yaw = rate * s;
    estimate.push_back({0.1 * k, std::sin(yaw) / rate, (1.0 - std::cos(yaw)) / rate, yaw});
  }
  const TrajectoryScore score = score_trajectory(estimate, truth);
  for (const SegmentError& e : score.rpe) {
    const double l = e.length;
    EXPECT_NEAR(e.r_rel, rate * 180.0 / std::numbers::pi, 1e-9) << l;
    // Over L the arc's chord is off the straight segment by |(sin(aL)/a - L, (1 - cos(aL))/a)|.
    const double expected =
        std::hypot(std::sin(rate * l) / rate - l, (1.0 - std::cos(rate * l)) / rate);
    EXPECT_NEAR(e.t_rel, 100.0 * expected / l, 1e-9) << l;
  }
}

TEST(TrajectoryScore, PosesOutsideTheTruthAreNotScoredAndShortTrajectoriesHaveNoLongSegments) {
  auto truth = straight_truth();
  truth.resize(31);  // 30 m
  auto estimate = poses_of(straight_truth());
  const TrajectoryScore score = score_trajectory(estimate, truth);
  EXPECT_EQ(score.scored, 31u);
  EXPECT_EQ(segment(score, 50.0).segments, 0u);
  EXPECT_TRUE(std::isnan(segment(score, 50.0).t_rel));
  EXPECT_EQ(segment(score, 20.0).segments, 11u);
}

TEST(BodyMotionScore, ErrorsAgainstTheVehicleTruth) {
  const auto truth = straight_truth();
  std::vector<motion::BodyEstimate> body;
  for (int k = 0; k < 10; ++k) {
    body.push_back(motion::planar_body_estimate(1.0 + 0.1 * k, motion::BodyStatus::ok,
                                                {10.3, 0.4, 0.05}, Eigen::Matrix3d::Constant(NAN)));
  }
  body.push_back(motion::BodyEstimate{});
  body.back().stamp = 3.0;
  const BodyMotionScore s = score_body_motion(body, truth);
  EXPECT_EQ(s.rows, 11u);
  EXPECT_EQ(s.scored, 10u);
  EXPECT_NEAR(s.coverage, 10.0 / 11.0, 1e-12);
  EXPECT_NEAR(s.speed_rmse, std::hypot(10.3, 0.4) - 10.0, 1e-12);
  EXPECT_NEAR(s.lateral_rmse, 0.4, 1e-12);
  EXPECT_NEAR(s.yaw_rate_rmse, 0.05, 1e-12);
  // The poses move at the speed column's 10 m/s too.
  EXPECT_EQ(s.pose_speed_scored, 10u);
  EXPECT_NEAR(s.pose_speed_rmse, std::hypot(10.3, 0.4) - 10.0, 1e-9);
}

// A speed column 2 % below the poses' own speed (nuscenes_0103's is 2.2 % low): the estimate
// that follows the poses is 0.2 m/s off the column and on the poses; rows within 0.25 s of the
// truth's ends have no pose speed.
TEST(BodyMotionScore, TheSpeedAgainstThePosesIgnoresAScaledSpeedColumn) {
  auto truth = straight_truth();
  for (VehicleSample& s : truth) s.speed *= 0.98;
  std::vector<motion::BodyEstimate> body;
  for (double t : {0.1, 5.0, 10.0, 29.9}) {
    body.push_back(motion::planar_body_estimate(t, motion::BodyStatus::ok, {10.0, 0.0, 0.0},
                                                Eigen::Matrix3d::Constant(NAN)));
  }
  const BodyMotionScore s = score_body_motion(body, truth);
  EXPECT_EQ(s.scored, 4u);
  EXPECT_NEAR(s.speed_rmse, 0.2, 1e-9);
  EXPECT_EQ(s.pose_speed_scored, 2u);
  EXPECT_NEAR(s.pose_speed_rmse, 0.0, 1e-9);
}

// A speed read 1 % high against the poses, and so 3.06 % high against a column 2 % below them:
// the scale is found against each reference, and without it nothing is left of the error (the
// drive's speed is constant, so a scale and an offset are one). White noise on top is what the
// RMSE without the scale keeps.
TEST(BodyMotionScore, TheSpeedScaleAgainstEachReferenceAndTheErrorWithoutIt) {
  auto truth = straight_truth();
  for (VehicleSample& s : truth) s.speed *= 0.98;
  std::vector<motion::BodyEstimate> body;
  for (double t = 1.0; t < 29.0; t += 0.5) {
    body.push_back(motion::planar_body_estimate(t, motion::BodyStatus::ok, {10.1, 0.0, 0.0},
                                                Eigen::Matrix3d::Constant(NAN)));
  }
  const BodyMotionScore s = score_body_motion(body, truth);
  EXPECT_NEAR(s.pose_speed_scale, 1.0, 1e-9);
  EXPECT_NEAR(s.speed_scale, 100.0 * (10.1 / 9.8 - 1.0), 1e-9);
  EXPECT_NEAR(s.pose_speed_rmse, 0.1, 1e-9);
  EXPECT_NEAR(s.pose_speed_rmse_without_scale, 0.0, 1e-6);
  EXPECT_NEAR(s.speed_rmse_without_scale, 0.0, 1e-6);

  sdk::SplitMix64 rng(7);
  for (motion::BodyEstimate& e : body) e.motion.linear.x() += 0.05 * rng.normal();
  const BodyMotionScore noisy = score_body_motion(body, truth);
  EXPECT_NEAR(noisy.pose_speed_scale, 1.0, 0.2);  // 3 sd: 0.05 m/s / sqrt(56) / 10 m/s = 0.07 %
  EXPECT_NEAR(noisy.pose_speed_rmse_without_scale, 0.05, 0.015);
  EXPECT_LT(noisy.pose_speed_rmse_without_scale, noisy.pose_speed_rmse);
  // Without rows, no scale.
  EXPECT_TRUE(std::isnan(score_body_motion({}, truth).pose_speed_scale));
}

// The straight drive estimated at `hz` with the speed off by white noise of `sigma` [m/s].
std::vector<motion::BodyEstimate> noisy_speed(double hz, double sigma, uint64_t seed) {
  sdk::SplitMix64 rng(seed);
  std::vector<motion::BodyEstimate> body;
  for (double t = 0.3; t < 29.7; t += 1.0 / hz) {
    body.push_back(motion::planar_body_estimate(t, motion::BodyStatus::ok,
                                                {10.0 + sigma * rng.normal(), 0.0, 0.0},
                                                Eigen::Matrix3d::Constant(NAN)));
  }
  return body;
}

double rms(const std::vector<SpeedError>& errors, double SpeedError::*of) {
  double sum = 0.0;
  for (const SpeedError& e : errors) sum += e.*of * (e.*of);
  return std::sqrt(sum / static_cast<double>(errors.size()));
}

// The rows' speed errors are the terms of the body-motion score's two speed RMSEs.
TEST(SpeedErrors, AreTheTermsOfTheBodyMotionScoresSpeedRmse) {
  auto truth = straight_truth();
  for (VehicleSample& s : truth) s.speed *= 0.98;  // a column off the poses, as on nuScenes
  const auto body = noisy_speed(13.0, 0.05, 3);
  const std::vector<SpeedError> errors = speed_errors(body, truth);
  ASSERT_EQ(errors.size(), body.size());
  const BodyMotionScore score = score_body_motion(body, truth);
  EXPECT_NEAR(rms(errors, &SpeedError::column), score.speed_rmse, 1e-12);
  EXPECT_NEAR(rms(errors, &SpeedError::poses), score.pose_speed_rmse, 1e-12);
}

// A motion against itself differs by nothing, sure of it; one with half the noise of another
// (at another rate, on other stamps) is told apart by a 30 s drive; two of the same noise are
// not.
TEST(SpeedErrors, ComparedWithAPairedBlockBootstrap) {
  const auto truth = straight_truth();
  const auto a = speed_errors(noisy_speed(20.0, 0.05, 1), truth);
  const RmseDifference same = compare_speed(a, a, &SpeedError::column);
  EXPECT_EQ(same.value, 0.0);
  EXPECT_EQ(same.low, 0.0);
  EXPECT_EQ(same.high, 0.0);
  const auto worse = speed_errors(noisy_speed(13.0, 0.10, 2), truth);
  const RmseDifference better = compare_speed(a, worse, &SpeedError::column);
  EXPECT_NEAR(better.value, -0.05, 0.01);
  EXPECT_LT(better.high, 0.0);
  EXPECT_LT(compare_speed(a, worse, &SpeedError::poses).high, 0.0);
  EXPECT_LE(better.low, better.value);
  const auto alike = speed_errors(noisy_speed(13.0, 0.05, 4), truth);
  const RmseDifference tie = compare_speed(a, alike, &SpeedError::column);
  EXPECT_LT(tie.low, 0.0);
  EXPECT_GT(tie.high, 0.0);
  EXPECT_TRUE(std::isnan(compare_speed(a, {}, &SpeedError::column).value));
}

// A drive along x whose speed swings 8 +- 3 m/s (period 2 pi s), sampled at 50 Hz for 30 s.
std::vector<VehicleSample> swinging_truth() {
  std::vector<VehicleSample> truth;
  for (int k = 0; k <= 1500; ++k) {
    const double t = 0.02 * k;
    truth.push_back(
        {{t, 8.0 * t + 3.0 * (1.0 - std::cos(t)), 0.0, 0.0}, 8.0 + 3.0 * std::sin(t), 0.0});
  }
  return truth;
}

// Estimates at ~14 Hz from 1 s to 29 s that carry the speed of `late` seconds before their stamp.
std::vector<motion::BodyEstimate> stamped_late(double late, double end = 29.0) {
  std::vector<motion::BodyEstimate> body;
  for (double t = 1.0; t < end; t += 0.07) {
    body.push_back(motion::planar_body_estimate(t, motion::BodyStatus::ok,
                                                {8.0 + 3.0 * std::sin(t - late), 0.0, 0.0},
                                                Eigen::Matrix3d::Constant(NAN)));
  }
  return body;
}

// Stamped 0.08 s late: the estimates meet the truth with their stamps moved by -0.08 s. The
// tolerance: the 5 ms search step refined by a parabola (the curve is smooth, symmetric about
// its minimum to second order); the pose speed, a chord over +-0.25 s, averages the sinusoid
// symmetrically and so does not move the minimum.
TEST(BodyMotionScore, TheClockOffsetIsTheShiftThatMatchesTheSpeedToThePoses) {
  const auto truth = swinging_truth();
  const BodyMotionScore s = score_body_motion(stamped_late(0.08), truth);
  EXPECT_NEAR(s.clock_offset, -0.08, 0.001);
  // What is left is the chord's loss of amplitude, 3 (1 - sin(0.25) / 0.25) / sqrt(2) m/s.
  EXPECT_NEAR(s.clock_offset_speed_rmse, 3.0 * (1.0 - std::sin(0.25) / 0.25) / std::sqrt(2.0),
              0.001);
  EXPECT_GT(s.pose_speed_rmse, 0.1);  // against the stamps as they are
  EXPECT_NEAR(estimate_clock_offset(stamped_late(-0.15), truth).offset, 0.15, 0.001);
  // Beyond the +-0.3 s searched, too few rows, no truth: not found.
  EXPECT_TRUE(std::isnan(estimate_clock_offset(stamped_late(0.5), truth).offset));
  const ClockOffset few = estimate_clock_offset(stamped_late(0.08, 2.3), truth);
  EXPECT_EQ(few.rows, 19u);
  EXPECT_TRUE(std::isnan(few.offset));
  EXPECT_TRUE(std::isnan(estimate_clock_offset(stamped_late(0.08), {}).rmse));
}

TEST(Tum, RoundTripAndErrors) {
  const std::vector<Pose2> poses = {{1.0, 2.0, 3.0, 0.5}, {1.1, 2.5, 3.1, -3.0}};
  const auto back = motion::parse_tum(motion::format_tum(poses), "t.tum");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NEAR(back[1].yaw, -3.0, 1e-8);
  EXPECT_NEAR(back[1].x, 2.5, 1e-9);
  try {
    motion::parse_tum("# header\n1 2 3 0 0 0 0 1\n2 2 x 0 0 0 0 1\n", "t.tum");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(
        e.what(),
        ::testing::HasSubstr(
            "t.tum:3: field 3 of 'stamp x y z qx qy qz qw': expected a finite number, found 'x'"));
  }
  EXPECT_THROW(motion::parse_tum("1 2 3 0 0 0 0 2\n", "t.tum"), InputError);
  EXPECT_THROW(motion::parse_tum("2 2 3 0 0 0 0 1\n1 2 3 0 0 0 0 1\n", "t.tum"), InputError);
  EXPECT_THROW(motion::parse_tum("", "t.tum"), InputError);
}

}  // namespace
}  // namespace rave
