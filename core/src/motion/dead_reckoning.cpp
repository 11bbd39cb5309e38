#include "rave/motion/dead_reckoning.hpp"

#include <algorithm>
#include <cmath>

#include "rave/error.hpp"
#include "rave/io/number_format.hpp"
#include "rave/motion/kinematics.hpp"

namespace rave::motion {

double gyro_rate_at(std::span<const GyroSample> gyro, double stamp) {
  if (stamp <= gyro.front().stamp) return gyro.front().yaw_rate;
  if (stamp >= gyro.back().stamp) return gyro.back().yaw_rate;
  const auto after = std::lower_bound(gyro.begin(), gyro.end(), stamp,
                                      [](const GyroSample& g, double s) { return g.stamp < s; });
  const auto before = after - 1;
  const double a = (stamp - before->stamp) / (after->stamp - before->stamp);
  return (1.0 - a) * before->yaw_rate + a * after->yaw_rate;
}

void check_gyro_span(std::span<const GyroSample> gyro, double first, double last,
                     const std::string& gyro_file) {
  if (!gyro.empty() && gyro.front().stamp <= first + kGyroMaxHold &&
      gyro.back().stamp >= last - kGyroMaxHold) {
    return;
  }
  const std::string found = gyro.empty()
                                ? std::string("no samples")
                                : "[" + io::text_number(gyro.front().stamp, "%.3f") + ", " +
                                      io::text_number(gyro.back().stamp, "%.3f") + "] s";
  throw InputError(gyro_file + ": expected gyro samples over [" + io::text_number(first, "%.3f") +
                   ", " + io::text_number(last, "%.3f") + "] s (to within " +
                   io::text_number(kGyroMaxHold, "%.0f") + " s at either end), found " + found);
}

void check_gyro_span(std::span<const GyroSample> gyro, std::span<const BodyEstimate> body,
                     const std::string& gyro_file) {
  const auto usable = [](const BodyEstimate& e) { return e.usable(); };
  const auto first = std::find_if(body.begin(), body.end(), usable);
  if (first == body.end()) return;
  const auto last = std::find_if(body.rbegin(), body.rend(), usable);
  check_gyro_span(gyro, first->stamp, last->stamp, gyro_file);
}

std::optional<double> GyroMeasurement::rate_at(double stamp) const {
  if (samples.empty() || !(stamp >= samples.front().stamp) || !(stamp <= samples.back().stamp)) {
    return std::nullopt;
  }
  return gyro_rate_at(samples, stamp);
}

double integrate_gyro(std::span<const GyroSample> gyro, double from, double to) {
  // Trapezoids between `from`, every sample strictly inside (from, to), and `to`.
  double sum = 0.0, t = from, rate = gyro_rate_at(gyro, from);
  auto it = std::upper_bound(gyro.begin(), gyro.end(), from,
                             [](double s, const GyroSample& g) { return s < g.stamp; });
  for (; it != gyro.end() && it->stamp < to; ++it) {
    sum += 0.5 * (rate + it->yaw_rate) * (it->stamp - t);
    t = it->stamp;
    rate = it->yaw_rate;
  }
  return sum + 0.5 * (rate + gyro_rate_at(gyro, to)) * (to - t);
}

std::vector<Pose2> integrate(std::span<const BodyEstimate> body, std::span<const GyroSample> gyro,
                             Integration rule) {
  const bool midpoint = rule == Integration::midpoint;
  std::vector<Pose2> poses;
  const BodyEstimate* previous = nullptr;
  for (const BodyEstimate& e : body) {
    if (!e.usable()) continue;
    if (previous == nullptr) {
      poses.push_back({e.stamp, 0.0, 0.0, 0.0});
      previous = &e;
      continue;
    }
    const double dt = e.stamp - previous->stamp;
    const Eigen::Vector3d mean =
        midpoint ? Eigen::Vector3d(0.5 * (planar_motion(*previous) + planar_motion(e)))
                 : planar_motion(*previous);
    const double dyaw =
        gyro.empty() ? mean(2) * dt : integrate_gyro(gyro, previous->stamp, e.stamp);
    Pose2 pose = poses.back();
    const double heading = midpoint ? pose.yaw + 0.5 * dyaw : pose.yaw;
    pose.stamp = e.stamp;
    pose.x += (std::cos(heading) * mean(0) - std::sin(heading) * mean(1)) * dt;
    pose.y += (std::sin(heading) * mean(0) + std::cos(heading) * mean(1)) * dt;
    pose.yaw = wrap_angle(pose.yaw + dyaw);
    poses.push_back(pose);
    previous = &e;
  }
  return poses;
}

std::vector<BodyEstimate> body_from_radar_estimates(const RadarMount& mount,
                                                    std::span<const io::EstimateRow> rows,
                                                    std::span<const GyroSample> gyro) {
  std::vector<BodyEstimate> body;
  body.reserve(rows.size());
  for (const io::EstimateRow& row : rows) {
    BodyEstimate e;
    e.stamp = row.stamp;
    const bool emitted = is_emitted(row.status);
    if (emitted) {
      const Eigen::Vector2d v_r = row.velocity.head<2>();
      const Eigen::Vector3d motion =
          gyro.empty() ? planar_body_from_radar_nonholonomic(mount, v_r)
                       : planar_body_from_radar(mount, v_r, gyro_rate_at(gyro, row.stamp));
      if (motion.allFinite()) {
        e = planar_body_estimate(row.stamp, BodyStatus::ok, motion, Eigen::Matrix3d::Constant(NAN));
        e.radars = e.measurements = 1;
      }
    }
    body.push_back(e);
  }
  return body;
}

std::vector<BodyEstimate> body_from_vehicle(std::span<const VehicleSample> vehicle) {
  std::vector<BodyEstimate> body;
  body.reserve(vehicle.size());
  for (const VehicleSample& s : vehicle) {
    body.push_back(planar_body_estimate(s.pose.stamp, BodyStatus::ok, {s.speed, 0.0, s.yaw_rate},
                                        Eigen::Matrix3d::Constant(NAN)));
  }
  return body;
}

}  // namespace rave::motion
