// Ground truth of a bag in the radar frame: poses differentiated, twists moved to the radar by the
// lever arm and interpolated at the scan stamps. Free of ROS headers (compiled as C++20 in
// rave_core, tested without a bag).
#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "rave/error.hpp"
#include "rave/io/bag_source.hpp"

namespace rave::io {

std::vector<BodyTwist> twists_from_poses(const std::vector<BodyPose>& poses,
                                         const std::string& what) {
  if (poses.size() < 2) {
    throw InputError(what + ": expected at least 2 poses to differentiate, found " +
                     std::to_string(poses.size()));
  }
  for (std::size_t k = 1; k < poses.size(); ++k) {
    if (!(poses[k].stamp > poses[k - 1].stamp)) {
      throw InputError(what + ": expected strictly increasing pose stamps, found " +
                       std::to_string(poses[k].stamp) + " after " +
                       std::to_string(poses[k - 1].stamp));
    }
  }
  std::vector<BodyTwist> twists(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1;
    const std::size_t b = k + 1 == poses.size() ? k : k + 1;
    const double dt = poses[b].stamp - poses[a].stamp;
    const Eigen::Matrix3d r_wb = poses[k].orientation.normalized().toRotationMatrix();
    twists[k].stamp = poses[k].stamp;
    twists[k].linear = r_wb.transpose() * (poses[b].position - poses[a].position) / dt;
    const Eigen::Quaterniond relative =
        poses[a].orientation.normalized().conjugate() * poses[b].orientation.normalized();
    const Eigen::AngleAxisd axis_angle(relative);
    twists[k].angular = axis_angle.axis() * axis_angle.angle() / dt;
  }
  return twists;
}

std::vector<TruthSample> radar_truth_at(const std::vector<BodyTwist>& twists,
                                        const SourceOptions& extrinsics,
                                        const std::vector<double>& stamps) {
  const Eigen::Matrix3d r_br = extrinsics.radar_rotation.normalized().toRotationMatrix();
  const auto radar_velocity = [&](const BodyTwist& t) -> Eigen::Vector3d {
    return r_br.transpose() * (t.linear + t.angular.cross(extrinsics.radar_translation));
  };
  std::vector<TruthSample> truth;
  if (twists.empty()) return truth;
  for (const double stamp : stamps) {
    if (stamp < twists.front().stamp || stamp > twists.back().stamp) continue;
    if (!truth.empty() && !(stamp > truth.back().stamp)) continue;  // one row per distinct stamp
    const auto after = std::lower_bound(twists.begin(), twists.end(), stamp,
                                        [](const BodyTwist& t, double s) { return t.stamp < s; });
    TruthSample sample;
    sample.stamp = stamp;
    if (after->stamp == stamp || after == twists.begin()) {
      sample.velocity = radar_velocity(*after);
    } else {
      // Interpolating the radar velocities equals moving the interpolated twist: both are linear.
      const auto before = after - 1;
      const double a = (stamp - before->stamp) / (after->stamp - before->stamp);
      sample.velocity = (1.0 - a) * radar_velocity(*before) + a * radar_velocity(*after);
    }
    truth.push_back(sample);
  }
  return truth;
}

}  // namespace rave::io
