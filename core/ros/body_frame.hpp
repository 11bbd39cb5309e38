// core/ros/body_frame.hpp - the radar's velocity moved into the robot's body frame.
//
// The radar is mounted at l (its origin in the body frame, the lever arm) with the rotation R
// taking radar-frame vectors to body-frame vectors: a rave::RadarMount (translation l,
// rotation R). A rigid body moving with v_b and turning with w_b (both in the body frame) moves
// the radar's origin with R v_r = v_b + w_b x l, so
//
//   v_b = R v_r - w_b x l,        cov(v_b) = R cov(v_r) R^T + [l]x cov(w_b) [l]x^T
//
// computed by rave/motion/kinematics.hpp (the one place this maths lives; the same convention as
// the bag reader's truth, rave/io/scan_source.hpp: v_r = R^T (v_b + w_b x l)). w_b comes from an
// IMU whose frame is the body frame; without one w_b = 0, which is right only when the body does
// not turn or l = 0.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>

#include "rave/rig.hpp"

namespace rave::ros_node {

struct AngularRate {
  double stamp = 0.0;
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();  // w_b [rad/s]
  // Unknown (sensor_msgs/Imu: element 0 = -1, or all zeros): no term in cov(v_b).
  std::optional<Eigen::Matrix3d> covariance;
};

struct BodyVelocity {
  Eigen::Vector3d velocity;
  Eigen::Matrix3d covariance;
};

BodyVelocity to_body_frame(const Eigen::Vector3d& radar_velocity,
                           const Eigen::Matrix3d& radar_covariance, const rave::RadarMount& mount,
                           const AngularRate& angular);

// The latest IMU samples, and the one nearest a scan's stamp.
class AngularRateBuffer {
 public:
  explicit AngularRateBuffer(std::size_t capacity = 1000) : capacity_(capacity) {}
  void add(const AngularRate& sample);
  // The sample nearest `stamp`, when one lies within max_age seconds of it.
  std::optional<AngularRate> nearest(double stamp, double max_age) const;

 private:
  std::size_t capacity_;
  std::deque<AngularRate> samples_;
};

}  // namespace rave::ros_node
