#include "rave/motion/fusion.hpp"

#include <gtest/gtest.h>

#include "rave/motion/kinematics.hpp"
#include "test_rigs.hpp"

namespace rave::motion {
namespace {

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
    options.smooth = smooth;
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

}  // namespace
}  // namespace rave::motion
