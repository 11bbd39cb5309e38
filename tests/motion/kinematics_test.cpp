#include "rave/motion/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rave/io/scan_source.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave::motion {
namespace {

RadarMount mount_at(double x, double y, double z, double roll, double pitch, double yaw) {
  return make_mount("radar", {x, y, z}, yaw, pitch, roll);
}

TEST(Kinematics, PlanarLeverArmMatchesTheDataSetsFormula) {
  // The shared data's README: v_radar = R(-yaw_m) (v - w*y_m, w*x_m).
  const RadarMount m = mount_at(3.663, -0.873, 0.0, 0.0, 0.0, -1.484186);
  const double v = 11.375, w = -0.066497;
  const Eigen::Vector3d vr = radar_velocity(m, {{v, 0, 0}, {0, 0, w}});
  const double c = std::cos(-m.yaw), s = std::sin(-m.yaw);
  const double ax = v - w * m.translation.y(), ay = w * m.translation.x();
  EXPECT_NEAR(vr.x(), c * ax - s * ay, 1e-12);
  EXPECT_NEAR(vr.y(), s * ax + c * ay, 1e-12);
  EXPECT_NEAR(vr.z(), 0.0, 1e-12);
  // The data readers' closed form for the same motion agrees to rounding.
  EXPECT_NEAR((radar_velocity_on_vehicle(m, v, w) - vr).norm(), 0.0, 1e-12);
}

TEST(Kinematics, JacobianAndDopplerRowsAgreeWithTheRadarVelocity) {
  const RadarMount m = mount_at(2.4, 0.8, 0.78, 0.05, -0.1, 1.54);
  const BodyMotion body{{8.0, 0.3, -0.1}, {0.02, -0.03, 0.25}};
  Eigen::Matrix<double, 6, 1> x;
  x << body.linear, body.angular;
  const Eigen::Vector3d vr = radar_velocity(m, body);
  EXPECT_NEAR((radar_velocity_jacobian(m) * x - vr).norm(), 0.0, 1e-12);
  for (const Eigen::Vector3d& direction :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(3, -2, 0.5), Eigen::Vector3d(-0.2, 4, -1)}) {
    // doppler = -u . v_r for a static target in direction u.
    EXPECT_NEAR(doppler_row(m, direction) * x, -direction.normalized().dot(vr), 1e-12);
  }
}

TEST(Kinematics, PlanarRowsAreTheFullRowsAtVzWxWyZero) {
  const RadarMount m = mount_at(-0.562, 0.628, 0.0, 0.0, 0.0, 3.044);
  const Eigen::Vector3d planar(5.0, -0.2, 0.3);  // vx, vy, wz
  const BodyMotion body{{planar(0), planar(1), 0}, {0, 0, planar(2)}};
  const Eigen::Vector3d vr = radar_velocity(m, body);
  EXPECT_NEAR((planar_radar_velocity_jacobian(m) * planar - vr.head<2>()).norm(), 0.0, 1e-12);
  const Eigen::Vector2d u(0.6, -0.8);
  EXPECT_NEAR(planar_doppler_row(m, u) * planar, -u.dot(vr.head<2>()), 1e-12);
  // By hand: -(R u), then -(t x R u)_z = -(t_x (Ru)_y - t_y (Ru)_x).
  const Eigen::Vector2d ru(std::cos(m.yaw) * u.x() - std::sin(m.yaw) * u.y(),
                           std::sin(m.yaw) * u.x() + std::cos(m.yaw) * u.y());
  const Eigen::Matrix<double, 1, 3> row = planar_doppler_row(m, u);
  EXPECT_NEAR(row(0), -ru.x(), 1e-12);
  EXPECT_NEAR(row(1), -ru.y(), 1e-12);
  EXPECT_NEAR(row(2), -(m.translation.x() * ru.y() - m.translation.y() * ru.x()), 1e-12);
}

TEST(Kinematics, BodyFromOneRadarInvertsTheLeverArm) {
  const RadarMount m = mount_at(3.86, 0.7, 0.0, 0.0, 0.0, 0.436);
  const Eigen::Vector3d truth(9.0, 0.0, -0.2);
  const Eigen::Vector2d vr = planar_radar_velocity_jacobian(m) * truth;
  EXPECT_NEAR((planar_body_from_radar(m, vr, truth(2)) - truth).norm(), 0.0, 1e-12);
  EXPECT_NEAR((planar_body_from_radar_nonholonomic(m, vr) - truth).norm(), 0.0, 1e-12);
  // On the car's y axis the yaw rate does not show in one radar's velocity.
  const RadarMount side = mount_at(0.0, 0.9, 0.0, 0.0, 0.0, 1.57);
  EXPECT_TRUE(planar_body_from_radar_nonholonomic(side, vr).hasNaN());
}

TEST(Kinematics, BodyVelocityFromARadarAndAGyroInvertsTheLeverArmIn3d) {
  const RadarMount m = mount_at(1.2, -0.4, 0.9, 0.1, -0.3, 2.0);
  const BodyMotion truth{{4.0, -0.5, 0.2}, {0.05, -0.1, 0.6}};
  const Eigen::Vector3d vr = radar_velocity(m, truth);
  EXPECT_NEAR((body_velocity_from_radar(m, vr, truth.angular) - truth.linear).norm(), 0.0, 1e-12);
  // The covariance is J diag(C_r, C_w) J^T for the map's Jacobian J, found here by differences
  // (the map is linear: exact up to rounding).
  Eigen::Matrix<double, 3, 6> jacobian;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    step(k) = 1.0;
    jacobian.col(k) =
        body_velocity_from_radar(m, vr + step.head<3>(), truth.angular + step.tail<3>()) -
        body_velocity_from_radar(m, vr, truth.angular);
  }
  Eigen::Matrix3d c_r, c_w;
  c_r << 0.04, 0.01, 0.0, 0.01, 0.09, -0.02, 0.0, -0.02, 0.25;
  c_w = Eigen::Vector3d(1e-4, 2e-4, 5e-4).asDiagonal();
  Eigen::Matrix<double, 6, 6> joint = Eigen::Matrix<double, 6, 6>::Zero();
  joint.topLeftCorner<3, 3>() = c_r;
  joint.bottomRightCorner<3, 3>() = c_w;
  EXPECT_NEAR(
      (body_velocity_covariance(m, c_r, c_w) - jacobian * joint * jacobian.transpose()).norm(), 0.0,
      1e-12);
  // Without the gyro's covariance only the rotated radar term is left.
  EXPECT_NEAR(
      (body_velocity_covariance(m, c_r, std::nullopt) - m.rotation * c_r * m.rotation.transpose())
          .norm(),
      0.0, 1e-15);
}

// The radar's velocity for the car motion `sample`.
Eigen::Vector2d radar_truth(const RadarMount& m, double v, double w) {
  return radar_velocity(m, {{v, 0, 0}, {0, 0, w}}).head<2>();
}

// Each radar's truth.csv follows from vehicle.csv and radars.toml with this maths, to the 5
// decimals of the files. The data sets made it differently: RadarScenes from the nearest odometry
// sample, nuScenes from the ego poses' velocities interpolated at the scan: each radar must match
// one of the two everywhere.
void expect_truth_follows_from_vehicle(const std::filesystem::path& rig_file) {
  const Rig rig = load_rig(rig_file);
  const auto vehicle = read_vehicle_csv(rig_file.parent_path() / "vehicle.csv");
  for (const RadarMount& m : rig.radars) {
    const auto truth = io::read_truth_csv(m.folder / "truth.csv");
    std::size_t checked = 0;
    double worst_interpolated = 0.0, worst_nearest = 0.0;
    for (const TruthSample& t : truth) {
      auto after =
          std::lower_bound(vehicle.begin(), vehicle.end(), t.stamp,
                           [](const VehicleSample& s, double x) { return s.pose.stamp < x; });
      if (after == vehicle.begin() || after == vehicle.end()) continue;
      const auto before = after - 1;
      const double a = (t.stamp - before->pose.stamp) / (after->pose.stamp - before->pose.stamp);
      const double v = before->speed + a * (after->speed - before->speed);
      const double w = before->yaw_rate + a * (after->yaw_rate - before->yaw_rate);
      const VehicleSample& nearest = a < 0.5 ? *before : *after;
      const Eigen::Vector2d measured = t.velocity.head<2>();
      worst_interpolated =
          std::max(worst_interpolated, (radar_truth(m, v, w) - measured).cwiseAbs().maxCoeff());
      worst_nearest = std::max(
          worst_nearest,
          (radar_truth(m, nearest.speed, nearest.yaw_rate) - measured).cwiseAbs().maxCoeff());
      ++checked;
    }
    EXPECT_GT(checked, 10u) << m.name;
    EXPECT_LT(std::min(worst_interpolated, worst_nearest), 2e-5) << rig_file << " radar " << m.name;
  }
}

TEST(Kinematics, CommittedExcerptTruthFollowsFromVehicleMotion) {
  expect_truth_follows_from_vehicle(std::filesystem::path(RAVE_TEST_DATA_DIR) /
                                    "radarscenes_108_rig_excerpt/radars.toml");
}

TEST(Kinematics, SharedRigsTruthFollowsFromVehicleMotion) {
  const std::filesystem::path shared = test::shared_data_dir();
  if (!std::filesystem::exists(shared / "radarscenes_108/radars.toml")) {
    GTEST_SKIP() << "no shared data at " << shared << ": the committed excerpt covers this";
  }
  for (const char* rig : {"radarscenes_108", "nuscenes_0061", "nuscenes_0103"}) {
    expect_truth_follows_from_vehicle(shared / rig / "radars.toml");
  }
}

}  // namespace
}  // namespace rave::motion
