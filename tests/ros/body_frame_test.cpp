// The body-frame velocity of core/ros/body_frame.hpp: sign and lever-arm convention.
#include "body_frame.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace rave::ros_node {
namespace {

// A body turning at w about z with the radar 1 m ahead: the radar moves sideways w x l faster
// than the body. Rigid motion, all in the body frame: R v_r = v_b + w x l.
TEST(BodyFrame, RemovesTheLeverArmTermOfARigidRotation) {
  rave::RadarMount e;
  e.translation = Eigen::Vector3d(1.0, 0.0, 0.0);
  e.rotation =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // radar x = body y
  const Eigen::Vector3d v_body(2.0, 0.0, 0.0), w(0.0, 0.0, 0.5);
  const Eigen::Vector3d radar_in_body = v_body + w.cross(e.translation);   // (2, 0.5, 0)
  const Eigen::Vector3d v_radar = e.rotation.transpose() * radar_in_body;  // in radar axes
  EXPECT_NEAR(v_radar.x(), 0.5, 1e-12);  // sideways for the body is forward for the radar
  EXPECT_NEAR(v_radar.y(), -2.0, 1e-12);
  AngularRate rate;
  rate.rate = w;
  const BodyVelocity b = to_body_frame(v_radar, Eigen::Matrix3d::Identity() * 0.01, e, rate);
  EXPECT_NEAR((b.velocity - v_body).norm(), 0.0, 1e-12);
  // The covariance rotates with the vector (isotropic here: unchanged), no gyro term when unknown.
  EXPECT_NEAR((b.covariance - Eigen::Matrix3d::Identity() * 0.01).norm(), 0.0, 1e-15);
  rate.covariance = Eigen::Matrix3d::Identity() * 1e-4;
  const BodyVelocity with_gyro =
      to_body_frame(v_radar, Eigen::Matrix3d::Identity() * 0.01, e, rate);
  // w x l with l along x: the z rate's noise reaches vy, the y rate's reaches vz; none reaches vx.
  EXPECT_NEAR(with_gyro.covariance(0, 0), 0.01, 1e-15);
  EXPECT_NEAR(with_gyro.covariance(1, 1), 0.01 + 1e-4, 1e-15);
  EXPECT_NEAR(with_gyro.covariance(2, 2), 0.01 + 1e-4, 1e-15);
}

TEST(BodyFrame, NearestRateWithinTheAgeOrNone) {
  AngularRateBuffer buffer(3);
  for (int k = 0; k < 5; ++k)
    buffer.add({1.0 + 0.01 * k, Eigen::Vector3d::Constant(k), std::nullopt});
  EXPECT_EQ(buffer.nearest(1.031, 0.005)->stamp, 1.03);
  EXPECT_FALSE(buffer.nearest(1.00, 0.005));  // dropped: the buffer keeps the newest 3
  EXPECT_FALSE(buffer.nearest(2.0, 0.05));
}

}  // namespace
}  // namespace rave::ros_node
