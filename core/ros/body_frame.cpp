#include "body_frame.hpp"

#include <cmath>

#include "rave/motion/kinematics.hpp"

namespace rave::ros_node {

BodyVelocity to_body_frame(const Eigen::Vector3d& radar_velocity,
                           const Eigen::Matrix3d& radar_covariance, const rave::RadarMount& mount,
                           const AngularRate& angular) {
  return {motion::body_velocity_from_radar(mount, radar_velocity, angular.rate),
          motion::body_velocity_covariance(mount, radar_covariance, angular.covariance)};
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
