// rave/motion/kinematics.hpp - a rigid vehicle's motion as each of its radars sees it.
//
// The body motion is (v, w) at the car-frame origin: v the linear velocity, w the angular
// velocity, both in the car frame. A radar mounted at t with rotation R (radar -> car, see
// rig.hpp) moves with the car point t, so its velocity in its own frame is
//
//     v_r = R^T (v + w x t)                                    (the lever arm)
//
// (Kellner et al., "Instantaneous ego-motion estimation using multiple Doppler radars",
// ICRA 2014, eq. 3). A static detection in direction u (unit, radar frame) then has
//
//     doppler = -u . v_r = -(R u) . v - (t x R u) . w
//
// which is linear in (v, w): one row of the linear model that a multi-radar estimator solves.
// Planar motion (2-D radars on a planar rig) keeps (vx, vy, wz) and drops vz, wx, wy.
// Every function here is the one place this maths lives; fusion, odometry and the truth check
// call it.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "rave/rig.hpp"

namespace rave::motion {

struct BodyMotion {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // v [m/s], car frame
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // w [rad/s], car frame
};

// v_r = R^T (v + w x t).
Eigen::Vector3d radar_velocity(const RadarMount& mount, const BodyMotion& body);

// The 3x6 matrix M with v_r = M [v; w]: M = R^T [I, -[t]x].
Eigen::Matrix<double, 3, 6> radar_velocity_jacobian(const RadarMount& mount);
// The planar part: the radar's (vx, vy) from (vx, vy, wz) (a 2x3 matrix). Needs a planar mount.
Eigen::Matrix<double, 2, 3> planar_radar_velocity_jacobian(const RadarMount& mount);

// One detection's row of the linear model: doppler = row . [vx, vy, vz, wx, wy, wz], for a
// detection direction `direction` in the radar frame (normalised here; must be non-zero).
Eigen::Matrix<double, 1, 6> doppler_row(const RadarMount& mount, const Eigen::Vector3d& direction);
// The planar row: doppler = row . [vx, vy, wz], for a direction (x, y) in the radar's plane.
Eigen::Matrix<double, 1, 3> planar_doppler_row(const RadarMount& mount,
                                               const Eigen::Vector2d& direction);

// The car's velocity v from one radar's velocity v_r (in the radar frame) and the car's angular
// velocity w (a gyro, car frame): v = R v_r - w x t, radar_velocity solved for v.
Eigen::Vector3d body_velocity_from_radar(const RadarMount& mount,
                                         const Eigen::Vector3d& radar_velocity,
                                         const Eigen::Vector3d& angular);
// Its covariance for independent v_r and w: R C_r R^T + [t]x C_w [t]x^T, the second term only when
// C_w is known (without it, w is taken as exact).
Eigen::Matrix3d body_velocity_covariance(const RadarMount& mount,
                                         const Eigen::Matrix3d& radar_covariance,
                                         const std::optional<Eigen::Matrix3d>& angular_covariance);

// The car's planar motion (vx, vy, wz) from one planar radar's velocity (vx, vy in its frame)
// and a known yaw rate wz (a gyro): v = R v_r - w x t.
Eigen::Vector3d planar_body_from_radar(const RadarMount& mount,
                                       const Eigen::Vector2d& radar_velocity, double yaw_rate);
// The same without a gyro, assuming the car does not slide sideways at its origin (vy = 0, true
// of a car on the rear axle): solves the radar's two equations for (vx, wz). All NaN when the
// radar sits within 1 cm of the car's y axis (t_x = 0), where wz is not observable.
Eigen::Vector3d planar_body_from_radar_nonholonomic(const RadarMount& mount,
                                                    const Eigen::Vector2d& radar_velocity);

}  // namespace rave::motion
