// The frame conversions of bag ground truth (no bag needed).
#include <gtest/gtest.h>

#include <numbers>

#include "rave/error.hpp"
#include "rave/io/bag_source.hpp"

namespace rave::io {
namespace {

TEST(BagTruth, LeverArmAndRotationIntoTheRadarFrame) {
  // Body moves forward at 1 m/s turning at 0.5 rad/s; the radar sits 1 m to the left, looking left.
  BodyTwist t{10.0, {1.0, 0.0, 0.0}, {0.0, 0.0, 0.5}};
  SourceOptions extrinsics;
  extrinsics.radar_translation = {0.0, 1.0, 0.0};
  extrinsics.radar_rotation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  const auto truth = radar_truth_at({t}, extrinsics, {10.0});
  ASSERT_EQ(truth.size(), 1u);
  // v_b + w x p = (1 - 0.5, 0, 0); in the radar frame (x = body y): (0, -0.5, 0).
  EXPECT_NEAR(truth[0].velocity.x(), 0.0, 1e-12);
  EXPECT_NEAR(truth[0].velocity.y(), -0.5, 1e-12);
  EXPECT_NEAR(truth[0].velocity.z(), 0.0, 1e-12);
}

TEST(BagTruth, InterpolatesLinearlyAndDropsStampsOutsideTheSpan) {
  const std::vector<BodyTwist> twists = {{0.0, {0.0, 0.0, 0.0}, {0, 0, 0}},
                                         {1.0, {2.0, 4.0, 0.0}, {0, 0, 0}}};
  const auto truth = radar_truth_at(twists, SourceOptions{}, {-0.5, 0.25, 1.0, 1.5});
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_DOUBLE_EQ(truth[0].stamp, 0.25);
  EXPECT_NEAR(truth[0].velocity.x(), 0.5, 1e-12);
  EXPECT_NEAR(truth[0].velocity.y(), 1.0, 1e-12);
  EXPECT_NEAR(truth[1].velocity.x(), 2.0, 1e-12);
}

TEST(BagTruth, PosesGiveBodyFrameVelocitiesByCentralDifferences) {
  // A body on a circle of radius 2 around the origin at w = 0.5 rad/s, facing along its path:
  // in the body frame it moves forward at w r = 1 m/s and yaws at 0.5 rad/s.
  std::vector<BodyPose> poses;
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.05 * k, a = 0.5 * t;
    poses.push_back({t,
                     {2.0 * std::cos(a), 2.0 * std::sin(a), 0.0},
                     Eigen::Quaterniond(
                         Eigen::AngleAxisd(a + std::numbers::pi / 2, Eigen::Vector3d::UnitZ()))});
  }
  const auto twists = twists_from_poses(poses, "test");
  ASSERT_EQ(twists.size(), poses.size());
  // Central differences of a circle: chord / time, cos-error ~ (w dt)^2 / 6.
  EXPECT_NEAR(twists[10].linear.x(), 1.0, 1e-3);
  EXPECT_NEAR(twists[10].linear.y(), 0.0, 3e-2);
  EXPECT_NEAR(twists[10].angular.z(), 0.5, 1e-9);
}

TEST(BagTruth, PosesNeedIncreasingStamps) {
  const BodyPose pose{1.0, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()};
  const std::vector<BodyPose> poses = {pose, pose};
  EXPECT_THROW(twists_from_poses(poses, "topic /pose"), InputError);
  EXPECT_THROW(twists_from_poses({poses[0]}, "topic /pose"), InputError);
}

}  // namespace
}  // namespace rave::io
