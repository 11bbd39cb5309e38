#include "rave/motion/mounting_calibration.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "rave/motion/kinematics.hpp"
#include "test_rigs.hpp"

namespace rave::motion {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A car driving without side slip, speeding up and turning: the body motion at step k.
BodyMotion car_motion(int k) {
  BodyMotion m;
  m.linear.x() = 4.0 + 0.1 * k;
  m.angular.z() = 0.15 * std::sin(0.05 * k);
  return m;
}

struct Recording {
  std::vector<std::vector<ScanEstimate>> estimates;
  std::vector<BodyEstimate> body;
};

// What the radars of `configured` measure when their true yaws are off by `errors` [rad].
Recording record(const Rig& configured, const std::vector<double>& errors, int steps) {
  Recording out;
  out.estimates.resize(configured.radars.size());
  for (int k = 0; k < steps; ++k) {
    const double stamp = 0.1 * k;
    const BodyMotion motion = car_motion(k);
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

TEST(MountingYaw, RecoversEachRadarsErrorWithoutGroundTruth) {
  const Rig rig = test::three_radars();
  const std::vector<double> errors = {0.5 * kDeg, -1.4 * kDeg, 0.0};
  const Recording data = record(rig, errors, 200);
  const std::vector<MountingYawError> found = estimate_mounting_yaw(rig, data.estimates, data.body);
  ASSERT_EQ(found.size(), 3u);
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_TRUE(found[r].estimated) << found[r].radar;
    EXPECT_EQ(found[r].radar, rig.radars[r].name);
    // Exact measurements and the exact yaw rate: only rounding is left.
    EXPECT_NEAR(found[r].yaw_error, errors[r], 1e-9) << found[r].radar;
    EXPECT_NEAR(found[r].spread, 0.0, 1e-9);
  }
  // The corrected rig's radars see the motion as they measured it.
  const Rig fixed = corrected_rig(rig, found);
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
  const auto found = estimate_mounting_yaw(rig, data.estimates, data.body);
  for (std::size_t r = 0; r < 3; ++r) EXPECT_NEAR(found[r].yaw_error, errors[r], 0.01 * kDeg);

  MountingYawOptions strict;
  strict.min_speed = 100.0;  // no scan is that fast: nothing is estimated, the yaw stays
  const auto none = estimate_mounting_yaw(rig, data.estimates, data.body, strict);
  for (const MountingYawError& e : none) {
    EXPECT_FALSE(e.estimated);
    EXPECT_EQ(e.scans, 0u);
  }
  const Rig same = corrected_rig(rig, none);
  for (std::size_t r = 0; r < 3; ++r) EXPECT_EQ(same.radars[r].yaw, rig.radars[r].yaw);
}

TEST(MountingYaw, DescribedInDegreesWithItsSpreadAndScans) {
  MountingYawError found{"left", 0.5 * kDeg, 180, 0.21 * kDeg, true};
  EXPECT_EQ(describe(found), "mounting yaw +0.500 deg (spread 0.210 deg, 180 scans)");
  EXPECT_EQ(describe(MountingYawError{"front", 0.0, 12, 0.0, false}),
            "mounting yaw not estimated (12 usable scans)");
}

}  // namespace
}  // namespace rave::motion
