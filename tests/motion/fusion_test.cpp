#include "rave/motion/fusion.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rave/motion/kinematics.hpp"
#include "rave/motion/rig_estimator.hpp"
#include "rave/sdk/random.hpp"
#include "test_rigs.hpp"

namespace rave::motion {
namespace {

using ::testing::StrEq;
using ::testing::ThrowsMessage;

// Radar r's exact velocity for the planar motion x, at `stamp`.
RadarVelocity measure(const Rig& rig, std::size_t r, double stamp, const Eigen::Vector3d& x) {
  RadarVelocity m;
  m.stamp = stamp;
  m.radar = r;
  m.usable = true;
  m.velocity = planar_radar_velocity_jacobian(rig.radars[r]) * x;
  m.covariance = Eigen::Matrix2d::Identity() * 1e-4;
  return m;
}

// Three asynchronous radars at 13 Hz, 20 ms apart, seeing a constant motion.
std::vector<RadarVelocity> constant_motion(const Rig& rig, const Eigen::Vector3d& x, int scans) {
  std::vector<std::vector<RadarVelocity>> per_radar(3);
  for (std::size_t r = 0; r < 3; ++r) {
    for (int k = 0; k < scans; ++k)
      per_radar[r].push_back(measure(rig, r, 0.077 * k + 0.02 * r, x));
  }
  return merge_in_time(per_radar);
}

TEST(Fusion, OutputStepsAreTheDistinctScanStampsInOrder) {
  const Rig rig = test::three_radars();
  const auto merged = constant_motion(rig, {5, 0, 0.1}, 4);
  ASSERT_EQ(merged.size(), 12u);
  const auto steps = output_steps(merged);
  ASSERT_EQ(steps.size(), 12u);
  EXPECT_DOUBLE_EQ(steps[1], 0.02);
  EXPECT_TRUE(std::is_sorted(steps.begin(), steps.end()));
}

TEST(Fusion, NaiveRecoversAConstantMotionExactly) {
  const Rig rig = test::three_radars();
  const Eigen::Vector3d truth(8.0, 0.2, -0.3);
  const auto body = fuse_naive(rig, constant_motion(rig, truth, 10));
  ASSERT_EQ(body.size(), 30u);
  for (const BodyEstimate& e : body) {
    ASSERT_EQ(e.status, BodyStatus::ok) << e.stamp;
    EXPECT_NEAR((planar_motion(e) - truth).norm(), 0.0, 1e-9);
    EXPECT_GE(e.radars, 2u);
  }
}

TEST(Fusion, NaiveFailsWhereOnlyOneRadarIsInTheWindow) {
  const Rig rig = test::three_radars();
  // One radar alone gives two equations for three unknowns.
  const std::vector<RadarVelocity> merged = {measure(rig, 0, 0.0, {5, 0, 0.1}),
                                             measure(rig, 1, 1.0, {5, 0, 0.1})};
  const auto body = fuse_naive(rig, merged);
  ASSERT_EQ(body.size(), 2u);
  EXPECT_EQ(body[0].status, BodyStatus::failed);
  EXPECT_EQ(body[1].status, BodyStatus::failed);
}

TEST(Fusion, FilterConvergesAndRefusesAFailedRadar) {
  const Rig rig = test::three_radars();
  const Eigen::Vector3d truth(6.0, 0.0, 0.2);
  auto merged = constant_motion(rig, truth, 40);
  // The left radar locks onto a truck for ten scans: 3 m/s off.
  int spoiled = 0;
  for (RadarVelocity& m : merged) {
    if (m.radar == 1 && m.stamp > 1.0 && spoiled < 10) {
      m.velocity += Eigen::Vector2d(3.0, -1.0);
      ++spoiled;
    }
  }
  for (const bool smooth : {false, true}) {
    FilterFusionOptions options;
    options.motion_model.smooth = smooth;
    const auto body = fuse_filter(rig, merged, options);
    ASSERT_EQ(body.size(), merged.size());
    int predicted = 0;
    for (std::size_t k = 6; k < body.size(); ++k) {
      // A step whose only estimate was refused keeps the prediction.
      ASSERT_TRUE(body[k].usable()) << k;
      predicted += body[k].status == BodyStatus::predicted;
      EXPECT_NEAR((planar_motion(body[k]) - truth).norm(), 0.0, 0.01) << k << " smooth " << smooth;
    }
    EXPECT_EQ(predicted, 10);
  }
}

TEST(Fusion, FilterRefusesABadOption) {
  const Rig rig = test::three_radars();
  const std::vector<RadarVelocity> merged = constant_motion(rig, {5, 0, 0}, 3);
  FilterFusionOptions floor;
  floor.measurement_floor_sigma = NAN;
  EXPECT_THAT([&] { fuse_filter(rig, merged, floor); },
              ThrowsMessage<std::invalid_argument>(
                  StrEq("filter fusion: measurement_floor_sigma: expected a finite number >= 0, "
                        "found nan")));
  FilterFusionOptions gap;
  gap.motion_model.max_gap = -1.0;  // the body filter checks its own fields
  EXPECT_THROW(fuse_filter(rig, merged, gap), std::invalid_argument);
}

TEST(Fusion, FilterPredictsOverAGapAndFailsBeyondMaxGap) {
  const Rig rig = test::three_radars();
  std::vector<RadarVelocity> merged = constant_motion(rig, {5, 0, 0}, 10);
  RadarVelocity unusable = merged.back();
  unusable.usable = false;
  unusable.stamp += 0.1;
  merged.push_back(unusable);
  unusable.stamp += 1.0;
  merged.push_back(unusable);
  const auto body = fuse_filter(rig, merged);
  EXPECT_EQ(body[body.size() - 2].status, BodyStatus::predicted);
  EXPECT_EQ(body.back().status, BodyStatus::failed);
}

// The radars' velocities with 0.1 m/s of noise: on this rig's 1-2 m lever arms that is a yaw
// rate about 0.02 rad/s off at worst after the smoother. An exact gyro at 200 Hz (sd 0.005 rad/s at
// each step) brings the yaw rate to the gyro's; past the gyro's last sample the filter goes on
// without it.
TEST(Fusion, FilterTakesTheGyrosYawRate) {
  const Rig rig = test::three_radars();
  const Eigen::Vector3d truth(6.0, 0.0, 0.2);
  auto merged = constant_motion(rig, truth, 60);
  sdk::SplitMix64 rng(3);
  for (RadarVelocity& m : merged) {
    m.velocity += 0.1 * Eigen::Vector2d(rng.normal(), rng.normal());
    m.covariance = Eigen::Matrix2d::Identity() * 0.1 * 0.1;
  }
  std::vector<GyroSample> samples;
  for (int k = 0; k <= 600; ++k) samples.push_back({0.005 * k, truth.z()});  // up to 3 s
  const auto without = fuse_filter(rig, merged);
  const auto with = fuse_filter(rig, merged, {}, GyroMeasurement{samples});
  ASSERT_EQ(with.size(), without.size());
  double worst_without = 0.0, worst_with = 0.0;
  for (std::size_t k = 10; k < with.size(); ++k) {
    if (with[k].stamp > 2.5) continue;
    worst_without = std::max(worst_without, std::abs(without[k].motion.angular.z() - truth.z()));
    worst_with = std::max(worst_with, std::abs(with[k].motion.angular.z() - truth.z()));
  }
  EXPECT_GT(worst_without, 0.015);
  EXPECT_LT(worst_with, 0.005);
  // Beyond the samples (3 s on) the gyro measures nothing: the filter's own covariance grows
  // back above the gyro's.
  EXPECT_GT(with.back().covariance(5, 5), 0.005 * 0.005);
}

TEST(Fusion, AGyroMeasuresOnlyWithinItsSamples) {
  const std::vector<GyroSample> samples = {{1.0, 0.1}, {2.0, 0.3}};
  const GyroMeasurement gyro{samples};
  EXPECT_FALSE(gyro.rate_at(0.99).has_value());
  EXPECT_NEAR(*gyro.rate_at(1.5), 0.2, 1e-12);
  EXPECT_FALSE(gyro.rate_at(2.01).has_value());
  EXPECT_FALSE(GyroMeasurement{}.rate_at(1.5).has_value());
}

// A drive whose noise is known: the motion a random walk with the filter's own model
// (acceleration 0.3 m/s^2/sqrt(Hz), angular 0.05 rad/s^2/sqrt(Hz)), three radars at 13 Hz for
// 77 s, each estimate its radar's velocity plus noise of covariance 2^2 C + 0.03^2 I (C its
// reported covariance, 0.02 m/s along and 0.05 m/s across the boresight).
struct NoisyDrive {
  std::vector<RadarVelocity> merged;
  std::vector<Eigen::Vector3d> truth;  // at merged[k].stamp
};

NoisyDrive noisy_drive(const Rig& rig, uint64_t seed) {
  constexpr int kScans = 1000;  // per radar: 77 s
  constexpr double kScale = 2.0, kFloor = 0.03, kAcceleration = 0.3, kAngular = 0.05;
  const Eigen::Matrix2d c = Eigen::Vector2d(0.02 * 0.02, 0.05 * 0.05).asDiagonal();
  const Eigen::Matrix2d r = kScale * kScale * c + kFloor * kFloor * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d r_root = r.llt().matrixL();
  std::vector<std::vector<RadarVelocity>> per_radar(3);
  for (std::size_t radar = 0; radar < 3; ++radar) {
    for (int k = 0; k < kScans; ++k) {
      RadarVelocity m;
      m.stamp = 0.077 * k + 0.02 * static_cast<double>(radar);
      m.radar = radar;
      m.usable = true;
      m.covariance = c;
      per_radar[radar].push_back(m);
    }
  }
  NoisyDrive drive{merge_in_time(per_radar), {}};
  sdk::SplitMix64 rng(seed);
  Eigen::Vector3d x(8.0, 0.0, 0.05);
  double last = drive.merged.front().stamp;
  for (RadarVelocity& m : drive.merged) {
    const double dt = m.stamp - last;
    last = m.stamp;
    x += std::sqrt(dt) * Eigen::Vector3d(kAcceleration * rng.normal(), kAcceleration * rng.normal(),
                                         kAngular * rng.normal());
    m.velocity = planar_radar_velocity_jacobian(rig.radars[m.radar]) * x +
                 r_root * Eigen::Vector2d(rng.normal(), rng.normal());
    drive.truth.push_back(x);
  }
  return drive;
}

// The identification finds the noise the drive was made with, from the default start (1.7x to
// 3.3x off on each), and the fusion with it follows the motion as closely as with
// the true noise, and closer than with the defaults. Over eight seeds the estimates spread over
// scale 1.92-2.04, floor 0.028-0.035 m/s, acceleration 0.285-0.313 and angular 0.042-0.054; the
// error with them was within 0.3 % of the true noise's, and 7-10 % below the defaults'.
TEST(Fusion, NoiseIdentificationFindsTheNoiseADriveWasMadeWith) {
  const Rig rig = test::three_radars();
  const NoisyDrive drive = noisy_drive(rig, 11);
  const FilterNoiseIdentification found = identify_filter_noise(rig, drive.merged);
  EXPECT_TRUE(found.converged);
  EXPECT_NEAR(found.options.covariance_scale, 2.0, 0.2);
  EXPECT_NEAR(found.options.measurement_floor_sigma, 0.03, 0.01);
  EXPECT_NEAR(found.options.motion_model.acceleration_sigma, 0.3, 0.05);
  EXPECT_NEAR(found.options.motion_model.angular_acceleration_sigma, 0.05, 0.015);
  // Every other option is the start's; the search's forward-only runs do not leak out.
  EXPECT_EQ(found.options.motion_model.gate, FilterFusionOptions{}.motion_model.gate);
  EXPECT_TRUE(found.options.motion_model.smooth);
  const auto rmse = [&](const std::vector<BodyEstimate>& body) {
    double sum = 0.0;
    for (std::size_t k = 0; k < body.size(); ++k)
      sum += (planar_motion(body[k]) - drive.truth[k]).squaredNorm();
    return std::sqrt(sum / static_cast<double>(body.size()));
  };
  FilterFusionOptions true_noise;
  true_noise.covariance_scale = 2.0;
  true_noise.measurement_floor_sigma = 0.03;
  true_noise.motion_model.acceleration_sigma = 0.3;
  true_noise.motion_model.angular_acceleration_sigma = 0.05;
  const double with_found = rmse(fuse_filter(rig, drive.merged, found.options));
  EXPECT_LT(with_found, 1.01 * rmse(fuse_filter(rig, drive.merged, true_noise)));
  EXPECT_LT(with_found, 0.97 * rmse(fuse_filter(rig, drive.merged)));
  EXPECT_TRUE(found.identified);
  EXPECT_GT(found.measurements, 2900u);  // 3000 estimates, but those before the state is known
  EXPECT_THAT(describe(found), ::testing::HasSubstr("filter noise identified: covariance scale "));
}

// The noise identification is the filter fusion's: the naive fusion refuses it by name.
TEST(Fusion, OnlyTheFilterFusionTakesTheNoiseIdentification) {
  const Rig rig = test::three_radars();
  RigEstimateOptions options;
  options.fusion = FusionMethod::naive;
  options.identify_noise = true;
  EXPECT_THAT([&] { fuse_rig(rig, std::vector<std::vector<ScanEstimate>>(3), options); },
              ThrowsMessage<std::invalid_argument>(
                  StrEq("the noise identification serves the filter fusion only, found the naive "
                        "fusion")));
  options.fusion = FusionMethod::filter;
  EXPECT_TRUE(fuse_rig(rig, std::vector<std::vector<ScanEstimate>>(3), options).empty());
}

// Too short a drive identifies nothing: the start is kept, and said to be.
TEST(Fusion, NoiseIdentificationKeepsTheStartOnTooShortADrive) {
  const Rig rig = test::three_radars();
  const std::vector<RadarVelocity> merged = constant_motion(rig, {5, 0, 0.1}, 10);
  FilterFusionOptions start;
  start.covariance_scale = 1.5;
  const FilterNoiseIdentification found = identify_filter_noise(rig, merged, start);
  EXPECT_FALSE(found.identified);
  EXPECT_LT(found.measurements, kMinNoiseMeasurements);
  EXPECT_EQ(found.options.covariance_scale, 1.5);
  EXPECT_EQ(found.options.measurement_floor_sigma, start.measurement_floor_sigma);
  EXPECT_EQ(found.evaluations, 1);
  EXPECT_THAT(
      describe(found),
      ::testing::HasSubstr("filter noise not identified: " + std::to_string(found.measurements) +
                           " radar estimates met a determined prediction, fewer than 50"));
}

// A start outside the search's bounds and a bad option are refused by name.
TEST(Fusion, NoiseIdentificationRefusesABadStart) {
  const Rig rig = test::three_radars();
  const std::vector<RadarVelocity> merged = constant_motion(rig, {5, 0, 0}, 3);
  FilterFusionOptions zero_floor;
  zero_floor.measurement_floor_sigma = 0.0;
  EXPECT_THAT([&] { identify_filter_noise(rig, merged, zero_floor); },
              ThrowsMessage<std::invalid_argument>(
                  StrEq("filter noise identification: measurement_floor_sigma: expected a start "
                        "within [0.000100, 10.000000], found 0.000000")));
  FilterFusionOptions scale;
  scale.covariance_scale = -1.0;
  EXPECT_THROW(identify_filter_noise(rig, merged, scale), std::invalid_argument);
}

}  // namespace
}  // namespace rave::motion
