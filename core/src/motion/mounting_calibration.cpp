// Mounting yaw errors from the no-slip condition (rave/motion/mounting_calibration.hpp).
#include "rave/motion/mounting_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "option_checks.hpp"
#include "rave/eval/statistics.hpp"       // upper_median
#include "rave/motion/trajectory_io.hpp"  // wrap_angle

namespace rave::motion {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;  // what describe() prints

// The body's yaw rate at `stamp`: that of the nearest usable body estimate, if one lies within
// `tolerance` seconds.
bool yaw_rate_at(const std::vector<BodyEstimate>& body, double stamp, double tolerance,
                 double& yaw_rate) {
  const auto after = std::lower_bound(body.begin(), body.end(), stamp,
                                      [](const BodyEstimate& e, double t) { return e.stamp < t; });
  const BodyEstimate* best = nullptr;
  for (auto it : {after, after == body.begin() ? body.end() : std::prev(after)}) {
    if (it == body.end() || !it->usable()) continue;
    if (best == nullptr || std::abs(it->stamp - stamp) < std::abs(best->stamp - stamp)) best = &*it;
  }
  if (best == nullptr || !(std::abs(best->stamp - stamp) <= tolerance)) return false;
  yaw_rate = best->motion.angular.z();
  return std::isfinite(yaw_rate);
}

// Shares the common part of the radars' no-slip errors out between the mountings and the car's
// track angle (the posterior mean of the header), and sets each radar's yaw_error.
void share_common_error(MountingYawCalibration& calibration, double track_angle_sigma) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const MountingYawError& e : calibration.radars) {
    if (!e.estimated) continue;
    sum += e.no_slip_error;
    ++n;
  }
  calibration.estimated = n;
  if (n == 0) return;
  const double mean = sum / static_cast<double>(n);
  calibration.mean_no_slip_error = mean;
  if (n >= 2 && track_angle_sigma > 0.0) {
    double squares = 0.0;
    for (const MountingYawError& e : calibration.radars) {
      if (e.estimated) squares += (e.no_slip_error - mean) * (e.no_slip_error - mean);
    }
    // s^2 / n with the unbiased sample variance s^2 of the radars' errors.
    const double mean_variance = squares / static_cast<double>(n - 1) / static_cast<double>(n);
    calibration.mean_error_sigma = std::sqrt(mean_variance);
    const double prior = track_angle_sigma * track_angle_sigma;
    // An infinite sigma keeps the configured common yaw whole: the share is 1.
    const double share = std::isinf(prior) ? 1.0 : prior / (prior + mean_variance);
    calibration.track_angle = -mean * share;
  }
  for (MountingYawError& e : calibration.radars) {
    if (e.estimated) e.yaw_error = e.no_slip_error + calibration.track_angle;
  }
}

}  // namespace

void validate(const MountingYawOptions& options) {
  constexpr const char* kModule = "mounting yaw calibration";
  detail::require_positive(kModule, "min_speed", options.min_speed);
  detail::require_positive(kModule, "max_yaw_rate", options.max_yaw_rate);
  detail::require_positive(kModule, "max_stamp_gap", options.max_stamp_gap);
  if (!(options.track_angle_sigma >= 0.0)) {
    throw std::invalid_argument(std::string(kModule) +
                                ": track_angle_sigma: expected a number >= 0, found " +
                                std::to_string(options.track_angle_sigma));
  }
}

MountingYawCalibration estimate_mounting_yaw(
    const Rig& rig, const std::vector<std::vector<ScanEstimate>>& estimates,
    const std::vector<BodyEstimate>& body, const MountingYawOptions& options) {
  validate(options);
  MountingYawCalibration calibration;
  std::vector<MountingYawError>& errors = calibration.radars;
  for (std::size_t r = 0; r < rig.radars.size(); ++r) {
    const RadarMount& mount = rig.radars[r];
    MountingYawError& error = errors.emplace_back();
    error.radar = mount.name;
    if (!mount.planar() || r >= estimates.size()) continue;
    const double x = mount.translation.x();
    std::vector<double> scan_errors;
    for (const ScanEstimate& e : estimates[r]) {
      if (e.status != EstimateStatus::ok || !e.velocity.head<2>().allFinite()) continue;
      const Eigen::Vector2d measured = (mount.rotation * e.velocity).head<2>();
      const double speed = measured.norm();
      double w = 0.0;
      if (!(speed > options.min_speed) || !yaw_rate_at(body, e.stamp, options.max_stamp_gap, w) ||
          !(std::abs(w) <= options.max_yaw_rate)) {
        continue;
      }
      const double lateral = w * x;  // the radar's car-frame vy without slip
      if (!(speed > std::abs(lateral))) continue;
      // u - w y from the speed, with the sign of the measured car-frame vx (forward or reverse).
      const double along =
          std::copysign(std::sqrt(speed * speed - lateral * lateral), measured.x());
      const double predicted = std::atan2(lateral, along);
      scan_errors.push_back(wrap_angle(predicted - std::atan2(measured.y(), measured.x())));
    }
    error.scans = scan_errors.size();
    if (scan_errors.size() < std::max<std::size_t>(options.min_scans, 1)) continue;
    error.no_slip_error = upper_median(scan_errors);
    for (double& d : scan_errors) d = std::abs(d - error.no_slip_error);
    error.spread = upper_median(scan_errors);
    error.estimated = true;
  }
  share_common_error(calibration, options.track_angle_sigma);
  return calibration;
}

Rig corrected_rig(const Rig& rig, const MountingYawCalibration& calibration) {
  const std::vector<MountingYawError>& errors = calibration.radars;
  Rig out = rig;
  for (std::size_t r = 0; r < out.radars.size() && r < errors.size(); ++r) {
    if (!errors[r].estimated) continue;
    RadarMount& m = out.radars[r];
    m.yaw = wrap_angle(m.yaw + errors[r].yaw_error);
    m.rotation = mount_rotation(m.roll, m.pitch, m.yaw);
  }
  return out;
}

std::string describe(const MountingYawError& e) {
  char text[128];
  if (e.estimated) {
    std::snprintf(text, sizeof text,
                  "mounting yaw %+.3f deg (no slip %+.3f deg, spread %.3f deg, %zu scans)",
                  e.yaw_error * kDegrees, e.no_slip_error * kDegrees, e.spread * kDegrees, e.scans);
  } else {
    std::snprintf(text, sizeof text, "mounting yaw not estimated (%zu usable scans)", e.scans);
  }
  return text;
}

std::string describe(const MountingYawCalibration& c) {
  if (c.estimated == 0) return "track angle not estimated (no radar's yaw was)";
  if (c.estimated == 1) {
    return "track angle not estimated (one radar: its whole no-slip error is its mounting's)";
  }
  char text[160];
  std::snprintf(text, sizeof text,
                "track angle %+.3f deg (mean no-slip error %+.3f +- %.3f deg over %zu radars)",
                c.track_angle * kDegrees, c.mean_no_slip_error * kDegrees,
                c.mean_error_sigma * kDegrees, c.estimated);
  return text;
}

}  // namespace rave::motion
