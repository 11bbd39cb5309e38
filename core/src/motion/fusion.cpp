#include "rave/motion/fusion.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "nelder_mead.hpp"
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
  std::vector<bool> in_window(j.size());  // which radars have an estimate in this step's window
  for (const double step : output_steps(merged)) {
    while (first < merged.size() && merged[first].stamp < step - options.window) ++first;
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero(), spread = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::fill(in_window.begin(), in_window.end(), false);
    uint32_t used = 0, radars = 0;
    for (std::size_t k = first; k < merged.size() && merged[k].stamp <= step + options.window;
         ++k) {
      const RadarVelocity& m = merged[k];
      if (!m.usable) continue;
      const Matrix23& jr = j[m.radar];
      normal += jr.transpose() * jr;
      rhs += jr.transpose() * m.velocity;
      spread += jr.transpose() * m.covariance * jr;
      radars += !in_window[m.radar];
      in_window[m.radar] = true;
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
    e.radars = radars;
    e.measurements = used;
    out.push_back(e);
  }
  return out;
}

namespace {

void validate(const FilterFusionOptions& options) {
  detail::require_positive("filter fusion", "covariance_scale", options.covariance_scale);
  detail::require_non_negative("filter fusion", "measurement_floor_sigma",
                               options.measurement_floor_sigma);
  motion::validate(options.motion_model);
}

// The filter's forward pass: one step per distinct stamp, every radar scan at that stamp one
// update of it, then the gyro's (when it has a sample there).
BodyFilter run_filter(const std::vector<Matrix23>& j, std::span<const RadarVelocity> merged,
                      const FilterFusionOptions& options, const GyroMeasurement& gyro) {
  const Eigen::Matrix2d floor = options.measurement_floor_sigma * options.measurement_floor_sigma *
                                Eigen::Matrix2d::Identity();
  const double scale = options.covariance_scale * options.covariance_scale;
  BodyFilter filter(BodyAxes::planar, options.motion_model);
  std::vector<bool> updated(j.size());  // which radars updated this step
  for (std::size_t k = 0; k < merged.size();) {
    const double stamp = merged[k].stamp;
    filter.begin_step(stamp);
    std::fill(updated.begin(), updated.end(), false);
    uint32_t accepted = 0, radars = 0;
    for (; k < merged.size() && merged[k].stamp == stamp; ++k) {
      const RadarVelocity& m = merged[k];
      if (m.usable && filter.measure(j[m.radar], m.velocity, scale * m.covariance + floor)) {
        ++accepted;
        radars += !updated[m.radar];
        updated[m.radar] = true;
      }
    }
    filter.end_step(radars, accepted);
    if (const std::optional<double> rate = gyro.rate_at(stamp)) {
      filter.measure_yaw_rate(*rate, gyro.sigma);
    }
  }
  return filter;
}

// The identified values, in the order of the search's unknowns (their logarithms).
constexpr int kNoiseUnknowns = 4;

void set_noise(FilterFusionOptions& options, const Eigen::Vector4d& value) {
  options.covariance_scale = value(0);
  options.measurement_floor_sigma = value(1);
  options.motion_model.acceleration_sigma = value(2);
  options.motion_model.angular_acceleration_sigma = value(3);
}

Eigen::Vector4d noise_of(const FilterFusionOptions& options) {
  return {options.covariance_scale, options.measurement_floor_sigma,
          options.motion_model.acceleration_sigma, options.motion_model.angular_acceleration_sigma};
}

}  // namespace

std::vector<BodyEstimate> fuse_filter(const Rig& rig, std::span<const RadarVelocity> merged,
                                      const FilterFusionOptions& options,
                                      const GyroMeasurement& gyro) {
  validate(options);
  return run_filter(jacobians(rig), merged, options, gyro).finish();
}

FilterNoiseIdentification identify_filter_noise(const Rig& rig,
                                                std::span<const RadarVelocity> merged,
                                                const FilterFusionOptions& start,
                                                const FilterNoiseBounds& bounds) {
  validate(start);
  const Eigen::Vector4d low(bounds.min_covariance_scale, bounds.min_floor_sigma,
                            bounds.min_acceleration_sigma, bounds.min_angular_sigma);
  const Eigen::Vector4d high(bounds.max_covariance_scale, bounds.max_floor_sigma,
                             bounds.max_acceleration_sigma, bounds.max_angular_sigma);
  const Eigen::Vector4d first = noise_of(start);
  const char* names[kNoiseUnknowns] = {"covariance_scale", "measurement_floor_sigma",
                                       "motion_model.acceleration_sigma",
                                       "motion_model.angular_acceleration_sigma"};
  for (int i = 0; i < kNoiseUnknowns; ++i) {
    if (!(low(i) > 0.0 && low(i) <= first(i) && first(i) <= high(i))) {
      throw std::invalid_argument("filter noise identification: " + std::string(names[i]) +
                                  ": expected a start within [" + std::to_string(low(i)) + ", " +
                                  std::to_string(high(i)) + "], found " + std::to_string(first(i)));
    }
  }
  const std::vector<Matrix23> j = jacobians(rig);
  FilterFusionOptions trial = start;
  trial.motion_model.smooth = false;  // the likelihood is the forward pass's
  FilterNoiseIdentification out;
  out.options = start;
  const BodyFilter at_start = run_filter(j, merged, trial, {});
  out.measurements = at_start.likelihood_measurements();
  out.log_likelihood = at_start.log_likelihood();
  out.evaluations = 1;
  if (out.measurements < kMinNoiseMeasurements) return out;
  auto negative_log_likelihood = [&](const Eigen::VectorXd& log_value) {
    set_noise(trial, log_value.array().exp().matrix());
    return -run_filter(j, merged, trial, {}).log_likelihood();
  };
  // Steps of a factor 2 at first; converged within 2 % on every value and half a unit of
  // log-likelihood (a likelihood-ratio interval well inside one standard deviation).
  const detail::SimplexMinimum found =
      detail::minimize_simplex(negative_log_likelihood, first.array().log().matrix(),
                               {.step = std::log(2.0),
                                .max_evaluations = 300,
                                .x_tolerance = 0.02,
                                .f_tolerance = 0.5,
                                .lower = low.array().log().matrix(),
                                .upper = high.array().log().matrix()});
  set_noise(out.options, found.x.array().exp().min(high.array()).max(low.array()).matrix());
  out.identified = true;
  out.log_likelihood = -found.value;
  out.evaluations += found.evaluations;
  out.converged = found.converged;
  return out;
}

std::string describe(const FilterNoiseIdentification& noise) {
  const FilterFusionOptions& o = noise.options;
  char text[320];
  if (!noise.identified) {
    std::snprintf(text, sizeof text,
                  "filter noise not identified: %zu radar estimates met a determined prediction, "
                  "fewer than %zu; the configured noise is kept",
                  noise.measurements, kMinNoiseMeasurements);
    return text;
  }
  std::snprintf(text, sizeof text,
                "filter noise identified: covariance scale %.3g, floor %.3g m/s, acceleration "
                "%.3g m/s^2/sqrt(Hz), angular acceleration %.3g rad/s^2/sqrt(Hz) "
                "(log-likelihood %.1f of %zu radar estimates after %d filter runs%s)",
                o.covariance_scale, o.measurement_floor_sigma, o.motion_model.acceleration_sigma,
                o.motion_model.angular_acceleration_sigma, noise.log_likelihood, noise.measurements,
                noise.evaluations, noise.converged ? "" : ", not converged");
  return text;
}

}  // namespace rave::motion
