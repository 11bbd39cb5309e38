#include "rave/motion/dead_reckoning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "rave/error.hpp"

namespace rave::motion {
namespace {

std::vector<BodyEstimate> constant(double vx, double wz, double dt, int steps) {
  std::vector<BodyEstimate> body;
  for (int k = 0; k < steps; ++k) {
    body.push_back(planar_body_estimate(k * dt, BodyStatus::ok, {vx, 0.0, wz},
                                        Eigen::Matrix3d::Constant(NAN)));
  }
  return body;
}

TEST(DeadReckoning, StraightLineFromTheOrigin) {
  const auto poses = integrate(constant(10.0, 0.0, 0.05, 21));
  ASSERT_EQ(poses.size(), 21u);
  EXPECT_DOUBLE_EQ(poses.front().x, 0.0);
  EXPECT_NEAR(poses.back().x, 10.0, 1e-9);
  EXPECT_NEAR(poses.back().y, 0.0, 1e-12);
}

TEST(DeadReckoning, HalfCircleEndsWhereTheClosedFormsSay) {
  // A half circle in N steps of angle th: the steps sum to v dt (sin(th/2), cos(th/2)) / sin(th/2)
  // for Euler (each chord along the heading at its start) and v dt (0, 1) / sin(th/2) for the
  // midpoint rule (along the mean heading); the true end is the diameter (0, 2 v / w).
  const int n = 50;
  const double dt = 0.1, th = std::numbers::pi / n, w = th / dt, v = 10.0;
  const auto body = constant(v, w, dt, n + 1);
  const double d = v * dt / std::sin(th / 2.0);
  const auto midpoint = integrate(body, {}, Integration::midpoint);
  EXPECT_NEAR(midpoint.back().x, 0.0, 1e-9);
  EXPECT_NEAR(midpoint.back().y, d, 1e-9);
  EXPECT_NEAR(std::abs(midpoint.back().yaw), std::numbers::pi, 1e-9);  // wrapped: +-pi
  EXPECT_NEAR(d, 2.0 * v / w, 2.0 * v / w * 1e-3);  // second order: (th/2) / sin(th/2) - 1
  const auto euler = integrate(body, {}, Integration::euler);
  EXPECT_NEAR(euler.back().x, d * std::sin(th / 2.0), 1e-9);
  EXPECT_NEAR(euler.back().y, d * std::cos(th / 2.0), 1e-9);
}

TEST(DeadReckoning, FailedStepsAreBridgedAndAddNoPose) {
  auto body = constant(5.0, 0.0, 0.1, 11);
  body[5].status = BodyStatus::failed;
  const auto poses = integrate(body);
  ASSERT_EQ(poses.size(), 10u);
  EXPECT_NEAR(poses.back().x, 5.0, 1e-9);
}

TEST(DeadReckoning, GyroReplacesTheEstimatedYawRate) {
  // Estimates say no turn; the gyro says 0.1 rad/s, then a ramp.
  const auto body = constant(5.0, 0.0, 0.1, 11);
  std::vector<GyroSample> gyro;
  for (int k = 0; k <= 100; ++k) gyro.push_back({k * 0.01, 0.1 + 0.2 * k * 0.01});
  // The integral of 0.1 + 0.2 t over [0, 1] is 0.2, exact for the trapezoids of a line.
  EXPECT_NEAR(integrate_gyro(gyro, 0.0, 1.0), 0.2, 1e-12);
  EXPECT_NEAR(integrate_gyro(gyro, 0.255, 0.5), 0.1 * 0.245 + 0.1 * (0.25 - 0.255 * 0.255), 1e-12);
  const auto poses = integrate(body, gyro);
  EXPECT_NEAR(poses.back().yaw, 0.2, 1e-12);
  EXPECT_GT(poses.back().y, 0.0);
}

TEST(DeadReckoning, AGyroMustSpanTheStepsToWithinASecond) {
  // Steps from 0 to 10 s; a gyro over [0.5, 9.5] s holds its ends for 0.5 s: accepted.
  const auto body = constant(5.0, 0.0, 1.0, 11);
  std::vector<GyroSample> gyro;
  for (int k = 5; k <= 95; ++k) gyro.push_back({k * 0.1, 0.0});
  EXPECT_NO_THROW(check_gyro_span(gyro, body, "imu.csv"));
  // Ending 1.5 s early, or from another drive's clock: refused, naming the file and both spans.
  std::vector<GyroSample> early(gyro.begin(), gyro.end() - 10);
  EXPECT_THROW(check_gyro_span(early, body, "imu.csv"), InputError);
  for (GyroSample& g : gyro) g.stamp += 1000.0;
  try {
    check_gyro_span(gyro, body, "imu.csv");
    FAIL() << "a gyro of another clock was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "imu.csv: expected gyro samples over [0.000, 10.000] s (to within 1 s at either "
                 "end), found [1000.500, 1009.500] s");
  }
  // Steps that are none of them usable ask nothing of the gyro.
  auto failed = body;
  for (BodyEstimate& e : failed) e.status = BodyStatus::failed;
  EXPECT_NO_THROW(check_gyro_span(gyro, failed, "imu.csv"));
}

TEST(DeadReckoning, SingleRadarMovesToTheCarOrigin) {
  RadarMount m;
  m.translation = {3.4, 0.0, 0.5};
  m.yaw = 0.0;
  const Eigen::Vector3d truth(8.0, 0.0, 0.1);
  const Eigen::Vector2d vr = planar_radar_velocity_jacobian(m) * truth;
  std::vector<io::EstimateRow> rows(2);
  rows[0].stamp = 0.0;
  rows[0].status = EstimateStatus::ok;
  rows[0].velocity = {vr.x(), vr.y(), 0.0};
  rows[1].stamp = 0.1;
  rows[1].status = EstimateStatus::failed;
  const auto without_gyro = body_from_radar_estimates(m, rows);
  ASSERT_EQ(without_gyro.size(), 2u);
  EXPECT_NEAR((planar_motion(without_gyro[0]) - truth).norm(), 0.0, 1e-12);
  EXPECT_EQ(without_gyro[1].status, BodyStatus::failed);
  const std::vector<GyroSample> gyro = {{-1.0, 0.1}, {1.0, 0.1}};
  const auto with_gyro = body_from_radar_estimates(m, rows, gyro);
  EXPECT_NEAR((planar_motion(with_gyro[0]) - truth).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace rave::motion
