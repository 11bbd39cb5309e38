#include "rave/motion/fusion.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "axis_update.hpp"
#include "rave/motion/kinematics.hpp"

namespace rave::motion {

namespace {

using Matrix23 = Eigen::Matrix<double, 2, 3>;

// Below these (smoothed or filtered) standard deviations the state counts as estimated:
// before that, one radar's two equations have not yet pinned down all three unknowns.
constexpr double kEstimatedSpeedSigma = 1.0;    // [m/s]
constexpr double kEstimatedYawRateSigma = 0.1;  // [rad/s]
// The state before any measurement: nothing known (std 100 m/s, 10 rad/s).
const Eigen::Matrix3d kUnknown = Eigen::Vector3d(1e4, 1e4, 1e2).asDiagonal();

bool well_determined(const Eigen::Matrix3d& covariance) {
  return covariance(0, 0) < kEstimatedSpeedSigma * kEstimatedSpeedSigma &&
         covariance(1, 1) < kEstimatedSpeedSigma * kEstimatedSpeedSigma &&
         covariance(2, 2) < kEstimatedYawRateSigma * kEstimatedYawRateSigma;
}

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

namespace {

struct FilterStep {
  double stamp = 0.0;
  Eigen::Vector3d predicted_state, state;
  Eigen::Matrix3d predicted_covariance, covariance;
  bool restarted = false;  // the filter was reset here: do not smooth across
  double since_update = 0.0;
  uint32_t accepted = 0;
  std::set<std::size_t> radars;
};

// Adds one radar estimate to the state; false when it is refused by the gate.
bool update(const Matrix23& h, const RadarVelocity& m, const FilterFusionOptions& options,
            bool gating, Eigen::Vector3d& x, Eigen::Matrix3d& p) {
  const Eigen::Matrix2d r = m.covariance + options.measurement_floor_sigma *
                                               options.measurement_floor_sigma *
                                               Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d s = h * p * h.transpose() + r;
  const Eigen::Vector2d innovation = m.velocity - h * x;
  const Eigen::LDLT<Eigen::Matrix2d> s_solver(s);
  if (gating && innovation.dot(s_solver.solve(innovation)) > options.gate) return false;
  const Eigen::Matrix<double, 3, 2> gain = s_solver.solve(h * p).transpose();
  x += gain * innovation;
  const Eigen::Matrix3d i_kh = Eigen::Matrix3d::Identity() - gain * h;
  p = i_kh * p * i_kh.transpose() + gain * r * gain.transpose();  // Joseph form: stays PSD
  return true;
}

std::vector<FilterStep> forward_filter(const Rig& rig, std::span<const RadarVelocity> merged,
                                       const FilterFusionOptions& options,
                                       const GyroMeasurement& gyro) {
  const std::vector<Matrix23> j = jacobians(rig);
  const Eigen::Vector3d noise(options.acceleration_sigma * options.acceleration_sigma,
                              options.acceleration_sigma * options.acceleration_sigma,
                              options.yaw_acceleration_sigma * options.yaw_acceleration_sigma);
  std::vector<FilterStep> steps;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d p = kUnknown;
  double last_update = -kInfinity;
  std::size_t k = 0;
  while (k < merged.size()) {
    FilterStep step;
    step.stamp = merged[k].stamp;
    if (step.stamp - last_update > options.max_gap) {
      // Lost (or never had) the motion: start again from nothing rather than gating against a
      // stale state.
      x.setZero();
      p = kUnknown;
      step.restarted = true;
    } else if (!steps.empty()) {
      p += (noise * (step.stamp - steps.back().stamp)).asDiagonal();
    }
    step.predicted_state = x;
    step.predicted_covariance = p;
    for (; k < merged.size() && merged[k].stamp == step.stamp; ++k) {
      const RadarVelocity& m = merged[k];
      if (!m.usable) continue;
      if (update(j[m.radar], m, options, well_determined(p), x, p)) {
        ++step.accepted;
        step.radars.insert(m.radar);
      }
    }
    if (step.accepted > 0) {
      last_update = step.stamp;
      if (const std::optional<double> rate = gyro.rate_at(step.stamp)) {
        detail::measure_axis(x, p, 2, *rate, gyro.sigma);
      }
    }
    step.since_update = step.stamp - last_update;
    step.state = x;
    step.covariance = p;
    steps.push_back(std::move(step));
  }
  return steps;
}

// Rauch-Tung-Striebel with the identity transition: every state also learns from the future.
void smooth(std::vector<FilterStep>& steps) {
  for (std::size_t k = steps.size() - 1; k-- > 0;) {
    const FilterStep& next = steps[k + 1];
    if (next.restarted) continue;
    FilterStep& step = steps[k];
    const Eigen::Matrix3d gain = step.covariance * next.predicted_covariance.inverse();
    step.state += gain * (next.state - next.predicted_state);
    step.covariance += gain * (next.covariance - next.predicted_covariance) * gain.transpose();
  }
}

}  // namespace

std::vector<BodyEstimate> fuse_filter(const Rig& rig, std::span<const RadarVelocity> merged,
                                      const FilterFusionOptions& options,
                                      const GyroMeasurement& gyro) {
  std::vector<FilterStep> steps = forward_filter(rig, merged, options, gyro);
  if (options.smooth && !steps.empty()) smooth(steps);
  std::vector<BodyEstimate> out;
  out.reserve(steps.size());
  for (const FilterStep& step : steps) {
    BodyStatus status = step.accepted > 0 ? BodyStatus::ok : BodyStatus::predicted;
    if (step.since_update > options.max_gap || !well_determined(step.covariance)) {
      status = BodyStatus::failed;
    }
    BodyEstimate e = planar_body_estimate(step.stamp, status, step.state, step.covariance);
    e.radars = static_cast<uint32_t>(step.radars.size());
    e.measurements = step.accepted;
    out.push_back(e);
  }
  return out;
}

}  // namespace rave::motion
