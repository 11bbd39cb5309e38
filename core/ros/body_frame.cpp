#include "body_frame.hpp"

#include <cmath>

namespace rave::ros_node {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}
}  // namespace

BodyVelocity to_body_frame(const Eigen::Vector3d& radar_velocity,
                           const Eigen::Matrix3d& radar_covariance, const Extrinsics& extrinsics,
                           const AngularRate& angular) {
  const Eigen::Matrix3d r = extrinsics.rotation.normalized().toRotationMatrix();
  BodyVelocity body;
  body.velocity = r * radar_velocity - angular.rate.cross(extrinsics.lever_arm);
  body.covariance = r * radar_covariance * r.transpose();
  if (angular.covariance) {
    // w x l = -[l]x w: the same covariance either way round.
    const Eigen::Matrix3d l = skew(extrinsics.lever_arm);
    body.covariance += l * *angular.covariance * l.transpose();
  }
  return body;
}

void AngularRateBuffer::add(const AngularRate& sample) {
  samples_.push_back(sample);
  while (samples_.size() > capacity_) samples_.pop_front();
}

std::optional<AngularRate> AngularRateBuffer::nearest(double stamp, double max_age) const {
  std::optional<AngularRate> best;
  for (const AngularRate& s : samples_) {
    if (std::abs(s.stamp - stamp) <= max_age &&
        (!best || std::abs(s.stamp - stamp) < std::abs(best->stamp - stamp))) {
      best = s;
    }
  }
  return best;
}

}  // namespace rave::ros_node
