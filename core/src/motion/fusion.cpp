#include "rave/motion/fusion.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "option_checks.hpp"
#include "rave/motion/kinematics.hpp"

namespace rave::motion {

namespace {

using Matrix23 = Eigen::Matrix<double, 2, 3>;

std::vector<Matrix23> jacobians(const Rig& rig) {
  std::vector<Matrix23> j;
  for (const RadarMount& mount : rig.radars) j.push_back(planar_radar_velocity_jacobian(mount));
  return j;
}

}  // namespace

RadarVelocity radar_velocity_from_estimate(const ScanEstimate& estimate, std::size_t radar) {
  RadarVelocity r;
  r.stamp = estimate.stamp;
  r.radar = radar;
  r.usable = estimate.emitted() && estimate.velocity.head<2>().allFinite();
  if (r.usable) {
    r.velocity = estimate.velocity.head<2>();
    r.covariance = estimate.covariance.topLeftCorner<2, 2>();
    if (!r.covariance.allFinite()) r.covariance = Eigen::Matrix2d::Identity();
  }
  return r;
}

std::vector<RadarVelocity> merge_in_time(const std::vector<std::vector<RadarVelocity>>& per_radar) {
  std::vector<RadarVelocity> merged;
  for (const auto& radar : per_radar) merged.insert(merged.end(), radar.begin(), radar.end());
  std::stable_sort(merged.begin(), merged.end(),
                   [](const RadarVelocity& a, const RadarVelocity& b) {
                     return a.stamp < b.stamp || (a.stamp == b.stamp && a.radar < b.radar);
                   });
  return merged;
}

std::vector<double> output_steps(std::span<const RadarVelocity> merged) {
  std::vector<double> steps;
  for (const RadarVelocity& r : merged) {
    if (steps.empty() || r.stamp != steps.back()) steps.push_back(r.stamp);
  }
  return steps;
}

std::vector<BodyEstimate> fuse_naive(const Rig& rig, std::span<const RadarVelocity> merged,
                                     const NaiveFusionOptions& options) {
  const std::vector<Matrix23> j = jacobians(rig);
  std::vector<BodyEstimate> out;
  std::size_t first = 0;
  for (const double step : output_steps(merged)) {
    while (first < merged.size() && merged[first].stamp < step - options.window) ++first;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero(), spread = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::set<std::size_t> radars;
    uint32_t used = 0;
    for (std::size_t k = first; k < merged.size() && merged[k].stamp <= step + options.window;
         ++k) {
      const RadarVelocity& m = merged[k];
      if (!m.usable) continue;
      const Matrix23& jr = j[m.radar];
      normal += jr.transpose() * jr;
      rhs += jr.transpose() * m.velocity;
      spread += jr.transpose() * m.covariance * jr;
      radars.insert(m.radar);
      ++used;
    }
    BodyEstimate e;
    e.stamp = step;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(normal);
    // Rank 3 needs two radars at different mountings; a near-singular normal matrix (parallel
    // lever arms) fails the step rather than giving a wild yaw rate.
    if (used > 0 && eigen.eigenvalues()(0) > 1e-6 * eigen.eigenvalues()(2)) {
      const Eigen::Matrix3d inverse = normal.inverse();
      e = planar_body_estimate(step, BodyStatus::ok, inverse * rhs, inverse * spread * inverse);
    }
    e.radars = static_cast<uint32_t>(radars.size());
    e.measurements = used;
    out.push_back(e);
  }
  return out;
}

std::vector<BodyEstimate> fuse_filter(const Rig& rig, std::span<const RadarVelocity> merged,
                                      const FilterFusionOptions& options,
                                      const GyroMeasurement& gyro) {
  detail::require_non_negative("filter fusion", "measurement_floor_sigma",
                               options.measurement_floor_sigma);
  const std::vector<Matrix23> j = jacobians(rig);
  const Eigen::Matrix2d floor = options.measurement_floor_sigma * options.measurement_floor_sigma *
                                Eigen::Matrix2d::Identity();
  BodyFilter filter(BodyAxes::planar, options.motion_model);
  // One filter step per distinct stamp: every radar scan at that stamp is one update of it.
  for (std::size_t k = 0; k < merged.size();) {
    const double stamp = merged[k].stamp;
    filter.begin_step(stamp);
    std::set<std::size_t> radars;
    uint32_t accepted = 0;
    for (; k < merged.size() && merged[k].stamp == stamp; ++k) {
      const RadarVelocity& m = merged[k];
      if (m.usable && filter.measure(j[m.radar], m.velocity, m.covariance + floor)) {
        ++accepted;
        radars.insert(m.radar);
      }
    }
    filter.end_step(static_cast<uint32_t>(radars.size()), accepted);
    if (const std::optional<double> rate = gyro.rate_at(stamp)) {
      filter.measure_yaw_rate(*rate, gyro.sigma);
    }
  }
  return filter.finish();
}

}  // namespace rave::motion
