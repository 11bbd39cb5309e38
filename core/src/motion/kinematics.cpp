#include "rave/motion/kinematics.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cassert>
#include <cmath>

namespace rave::motion {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

}  // namespace

Eigen::Vector3d radar_velocity(const RadarMount& mount, const BodyMotion& body) {
  return mount.rotation.transpose() * (body.linear + body.angular.cross(mount.translation));
}

Eigen::Matrix<double, 3, 6> radar_velocity_jacobian(const RadarMount& mount) {
  Eigen::Matrix<double, 3, 6> m;
  // w x t = -t x w = -[t]x w.
  m.leftCols<3>() = mount.rotation.transpose();
  m.rightCols<3>() = -mount.rotation.transpose() * skew(mount.translation);
  return m;
}

Eigen::Matrix<double, 2, 3> planar_radar_velocity_jacobian(const RadarMount& mount) {
  assert(mount.planar());
  const Eigen::Matrix<double, 3, 6> full = radar_velocity_jacobian(mount);
  Eigen::Matrix<double, 2, 3> planar;
  planar << full.block<2, 2>(0, 0), full.block<2, 1>(0, 5);
  return planar;
}

Eigen::Matrix<double, 1, 6> doppler_row(const RadarMount& mount, const Eigen::Vector3d& direction) {
  assert(direction.norm() > 0.0);
  const Eigen::Vector3d u_car = mount.rotation * direction.normalized();
  Eigen::Matrix<double, 1, 6> row;
  row.leftCols<3>() = -u_car.transpose();
  row.rightCols<3>() = -mount.translation.cross(u_car).transpose();
  return row;
}

Eigen::Matrix<double, 1, 3> planar_doppler_row(const RadarMount& mount,
                                               const Eigen::Vector2d& direction) {
  assert(mount.planar());
  const Eigen::Matrix<double, 1, 6> full = doppler_row(mount, {direction.x(), direction.y(), 0.0});
  return {full(0), full(1), full(5)};
}

Eigen::Vector3d body_velocity_from_radar(const RadarMount& mount,
                                         const Eigen::Vector3d& radar_velocity,
                                         const Eigen::Vector3d& angular) {
  const Eigen::Vector3d v_car = mount.rotation * radar_velocity;
  return v_car - angular.cross(mount.translation);
}

Eigen::Matrix3d body_velocity_covariance(const RadarMount& mount,
                                         const Eigen::Matrix3d& radar_covariance,
                                         const std::optional<Eigen::Matrix3d>& angular_covariance) {
  Eigen::Matrix3d covariance = mount.rotation * radar_covariance * mount.rotation.transpose();
  if (angular_covariance) {
    // -w x t = [t]x w: the same covariance either way round.
    const Eigen::Matrix3d t = skew(mount.translation);
    covariance += t * *angular_covariance * t.transpose();
  }
  return covariance;
}

Eigen::Vector3d planar_body_from_radar(const RadarMount& mount,
                                       const Eigen::Vector2d& radar_velocity, double yaw_rate) {
  const Eigen::Vector3d v = body_velocity_from_radar(
      mount, {radar_velocity.x(), radar_velocity.y(), 0.0}, {0.0, 0.0, yaw_rate});
  return {v.x(), v.y(), yaw_rate};
}

Eigen::Vector3d planar_body_from_radar_nonholonomic(const RadarMount& mount,
                                                    const Eigen::Vector2d& radar_velocity) {
  // v_r = J [vx, vy, wz] with vy = 0: two equations in (vx, wz).
  const Eigen::Matrix<double, 2, 3> j = planar_radar_velocity_jacobian(mount);
  Eigen::Matrix2d a;
  a << j.col(0), j.col(2);
  const double det = a.determinant();
  // det = t_x: the yaw rate shows only through the sideways velocity w t_x of a radar ahead of
  // or behind the origin; within 1 cm of x = 0 it is not observable from this radar.
  if (std::abs(det) < 1e-2) return Eigen::Vector3d::Constant(NAN);
  const Eigen::Vector2d solution = a.inverse() * radar_velocity;
  return {solution(0), 0.0, solution(1)};
}

}  // namespace rave::motion
