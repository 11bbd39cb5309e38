#include "rave/motion/mounting_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rave/motion/kinematics.hpp"
#include "test_rigs.hpp"

namespace rave::motion {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A car speeding up and turning whose rear axle travels at `track_angle` [rad] to the rig's x
// axis (0: no side slip): the body motion at step k.
BodyMotion car_motion(int k, double track_angle = 0.0) {
  BodyMotion m;
  m.linear.x() = 4.0 + 0.1 * k;
  m.linear.y() = std::tan(track_angle) * m.linear.x();
  m.angular.z() = 0.15 * std::sin(0.05 * k);
  return m;
}

struct Recording {
  std::vector<std::vector<ScanEstimate>> estimates;
  std::vector<BodyEstimate> body;
};

// What the radars of `configured` measure when their true yaws are off by `errors` [rad].
Recording record(const Rig& configured, const std::vector<double>& errors, int steps,
                 double track_angle = 0.0) {
  Recording out;
  out.estimates.resize(configured.radars.size());
  for (int k = 0; k < steps; ++k) {
    const double stamp = 0.1 * k;
    const BodyMotion motion = car_motion(k, track_angle);
    BodyEstimate& b = out.body.emplace_back();
    b.stamp = stamp;
    b.status = BodyStatus::ok;
    b.motion = motion;
    for (std::size_t r = 0; r < configured.radars.size(); ++r) {
      RadarMount truth = configured.radars[r];
      truth.yaw += errors[r];
      truth.rotation = mount_rotation(truth.roll, truth.pitch, truth.yaw);
      ScanEstimate& e = out.estimates[r].emplace_back();
      e.stamp = stamp;
      e.status = EstimateStatus::ok;
      e.velocity = radar_velocity(truth, motion);
    }
  }
  return out;
}

// The no-slip condition taken as exact (track_angle_sigma 0), as the simulated car is.
MountingYawOptions exact_no_slip() {
  MountingYawOptions options;
  options.track_angle_sigma = 0.0;
  return options;
}

TEST(MountingYaw, RecoversEachRadarsErrorWithoutGroundTruth) {
  const Rig rig = test::three_radars();
  const std::vector<double> errors = {0.5 * kDeg, -1.4 * kDeg, 0.0};
  const Recording data = record(rig, errors, 200);
  const MountingYawCalibration calibration =
      estimate_mounting_yaw(rig, data.estimates, data.body, exact_no_slip());
  const std::vector<MountingYawError>& found = calibration.radars;
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(calibration.track_angle, 0.0);
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_TRUE(found[r].estimated) << found[r].radar;
    EXPECT_EQ(found[r].radar, rig.radars[r].name);
    // Exact measurements and the exact yaw rate: only rounding is left.
    EXPECT_NEAR(found[r].yaw_error, errors[r], 1e-9) << found[r].radar;
    EXPECT_EQ(found[r].no_slip_error, found[r].yaw_error);
    EXPECT_NEAR(found[r].spread, 0.0, 1e-9);
  }
  // The corrected rig's radars see the motion as they measured it.
  const Rig fixed = corrected_rig(rig, calibration);
  for (std::size_t r = 0; r < 3; ++r) {
    const Eigen::Vector3d predicted = radar_velocity(fixed.radars[r], car_motion(7));
    EXPECT_LT((predicted - data.estimates[r][7].velocity).norm(), 1e-9) << fixed.radars[r].name;
  }
}

// A tenth of the scans captured by movers (directions 20 degrees off) does not move the median
// by more than the spread of the rest; slow scans and scans during fast turns are not used.
TEST(MountingYaw, CapturedSlowAndFastTurningScansDoNotMoveIt) {
  const Rig rig = test::three_radars();
  const std::vector<double> errors = {0.8 * kDeg, 0.3 * kDeg, -0.6 * kDeg};
  Recording data = record(rig, errors, 200);
  for (auto& radar : data.estimates) {
    for (std::size_t k = 0; k < radar.size(); k += 10) {
      radar[k].velocity = mount_rotation(0, 0, 20 * kDeg) * radar[k].velocity;
    }
  }
  const auto found = estimate_mounting_yaw(rig, data.estimates, data.body, exact_no_slip()).radars;
  for (std::size_t r = 0; r < 3; ++r) EXPECT_NEAR(found[r].yaw_error, errors[r], 0.01 * kDeg);

  MountingYawOptions strict;
  strict.min_speed = 100.0;  // no scan is that fast: nothing is estimated, the yaw stays
  const auto none = estimate_mounting_yaw(rig, data.estimates, data.body, strict);
  EXPECT_EQ(none.estimated, 0u);
  EXPECT_EQ(none.track_angle, 0.0);
  for (const MountingYawError& e : none.radars) {
    EXPECT_FALSE(e.estimated);
    EXPECT_EQ(e.scans, 0u);
  }
  const Rig same = corrected_rig(rig, none);
  for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(same.radars[r].yaw, rig.radars[r].yaw);
}

// A rig whose radars agree with each other: their common no-slip error is the car's own track
// angle, and the mountings keep their configured common yaw.
TEST(MountingYaw, RadarsThatAgreeGiveTheCarsTrackAngle) {
  const Rig rig = test::three_radars();
  const double track = -0.6 * kDeg;  // nuscenes_0103's truth travels about 0.6 deg to the right
  const std::vector<double> errors = {0.05 * kDeg, -0.05 * kDeg, 0.0};
  const Recording data = record(rig, errors, 200, track);
  const MountingYawCalibration found = estimate_mounting_yaw(rig, data.estimates, data.body);
  ASSERT_EQ(found.estimated, 3u);
  // The posterior keeps sigma_t^2 / (sigma_t^2 + s^2 / n) of the common error as the track angle:
  // s = 0.05 deg here, so 0.992 of it; the scans' direction error from the body's slip is
  // second order (w x / u).
  EXPECT_NEAR(found.track_angle, track, 0.02 * kDeg);
  EXPECT_NEAR(found.mean_error_sigma, 0.05 * kDeg / std::sqrt(3.0), 0.005 * kDeg);
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_NEAR(found.radars[r].no_slip_error, errors[r] - track, 0.01 * kDeg);
    EXPECT_NEAR(found.radars[r].yaw_error, errors[r], 0.02 * kDeg) << found.radars[r].radar;
  }
}

// A rig whose radars disagree by a degree: its common error is taken as the mountings' (the
// car does not slip), most of it; the relative errors are corrected in full at any sigma.
TEST(MountingYaw, RadarsThatDisagreeAreCorrectedTowardsNoSlip) {
  const Rig rig = test::three_radars();
  const std::vector<double> errors = {1.5 * kDeg, -0.5 * kDeg, 0.9 * kDeg};  // mean +0.63 deg
  const Recording data = record(rig, errors, 200);
  const MountingYawCalibration found = estimate_mounting_yaw(rig, data.estimates, data.body);
  // s^2 = 1.053 deg^2 (the sample variance of the errors), s^2 / n = 0.351 deg^2 against
  // sigma_t^2 = 0.0625 deg^2: 15 % of the mean stays as the track angle.
  const double mean = (1.5 - 0.5 + 0.9) / 3.0 * kDeg;
  double variance = 0.0;
  for (const double e : errors) variance += (e - mean) * (e - mean) / 2.0;
  const double prior = 0.25 * kDeg * 0.25 * kDeg;
  EXPECT_NEAR(found.mean_no_slip_error, mean, 1e-9);
  EXPECT_NEAR(found.track_angle, -mean * prior / (prior + variance / 3.0), 1e-9);
  EXPECT_LT(std::abs(found.track_angle), 0.16 * mean);
  for (std::size_t r = 1; r < 3; ++r) {
    EXPECT_NEAR(found.radars[r].yaw_error - found.radars[0].yaw_error, errors[r] - errors[0], 1e-9);
  }

  MountingYawOptions keep_common;  // infinity: only the relative errors are corrected
  keep_common.track_angle_sigma = std::numeric_limits<double>::infinity();
  const auto relative = estimate_mounting_yaw(rig, data.estimates, data.body, keep_common);
  EXPECT_NEAR(relative.track_angle, -mean, 1e-9);
  double sum = 0.0;
  for (const MountingYawError& e : relative.radars) sum += e.yaw_error;
  EXPECT_NEAR(sum, 0.0, 1e-9);
}

// One radar has no scatter to weigh its calibration by: it takes its whole no-slip error.
TEST(MountingYaw, ASingleRadarTakesItsWholeError) {
  Rig rig = test::three_radars();
  rig.radars.resize(1);
  const Recording data = record(rig, {0.7 * kDeg}, 200);
  const MountingYawCalibration found = estimate_mounting_yaw(rig, data.estimates, data.body);
  EXPECT_EQ(found.estimated, 1u);
  EXPECT_EQ(found.track_angle, 0.0);
  EXPECT_NEAR(found.radars[0].yaw_error, 0.7 * kDeg, 1e-9);
}

TEST(MountingYaw, RefusesABadTrackAngleSigma) {
  const Rig rig = test::three_radars();
  const Recording data = record(rig, {0.0, 0.0, 0.0}, 30);
  for (const double bad : {-0.1, std::numeric_limits<double>::quiet_NaN()}) {
    MountingYawOptions options;
    options.track_angle_sigma = bad;
    try {
      estimate_mounting_yaw(rig, data.estimates, data.body, options);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("mounting yaw calibration: track_angle_sigma"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(MountingYaw, DescribedInDegreesWithItsSpreadAndScans) {
  MountingYawError found{"left", 0.5 * kDeg, 0.6 * kDeg, 180, 0.21 * kDeg, true};
  EXPECT_EQ(describe(found),
            "mounting yaw +0.500 deg (no slip +0.600 deg, spread 0.210 deg, 180 scans)");
  EXPECT_EQ(describe(MountingYawError{"front", 0.0, 0.0, 12, 0.0, false}),
            "mounting yaw not estimated (12 usable scans)");
  MountingYawCalibration rig;
  rig.track_angle = -0.437 * kDeg;
  rig.mean_no_slip_error = 0.475 * kDeg;
  rig.mean_error_sigma = 0.074 * kDeg;
  rig.estimated = 5;
  EXPECT_EQ(describe(rig),
            "track angle -0.437 deg (mean no-slip error +0.475 +- 0.074 deg over 5 radars)");
  rig.estimated = 1;
  EXPECT_EQ(describe(rig),
            "track angle not estimated (one radar: its whole no-slip error is its mounting's)");
  rig.estimated = 0;
  EXPECT_EQ(describe(rig), "track angle not estimated (no radar's yaw was)");
}

}  // namespace
}  // namespace rave::motion
