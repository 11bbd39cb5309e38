#include "rave/eval/trajectory.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "rave/eval/statistics.hpp"
#include "rave/io/number_format.hpp"

namespace rave {

namespace {

using motion::Pose2;
using motion::relative_pose;
using motion::VehicleSample;
using motion::wrap_angle;

constexpr double kDegrees = 180.0 / std::numbers::pi;

// The truth samples around `stamp` and the fraction between them; false outside the span.
bool bracket(std::span<const VehicleSample> truth, double stamp, std::size_t& before, double& a) {
  if (truth.empty() || stamp < truth.front().pose.stamp || stamp > truth.back().pose.stamp) {
    return false;
  }
  const auto after =
      std::lower_bound(truth.begin(), truth.end(), stamp,
                       [](const VehicleSample& s, double t) { return s.pose.stamp < t; });
  if (after == truth.begin()) {
    before = 0;
    a = 0.0;
    return true;
  }
  before = static_cast<std::size_t>(after - truth.begin()) - 1;
  a = (stamp - truth[before].pose.stamp) / (after->pose.stamp - truth[before].pose.stamp);
  return true;
}

}  // namespace

bool interpolate_vehicle_pose(std::span<const VehicleSample> truth, double stamp, Pose2& pose) {
  std::size_t k = 0;
  double a = 0.0;
  if (!bracket(truth, stamp, k, a)) return false;
  const Pose2& p0 = truth[k].pose;
  const Pose2& p1 = truth[std::min(k + 1, truth.size() - 1)].pose;
  pose = {stamp, p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y),
          wrap_angle(p0.yaw + a * wrap_angle(p1.yaw - p0.yaw))};
  return true;
}

motion::PlanarTransform align_se2(std::span<const Pose2> from, std::span<const Pose2> to) {
  auto positions = [](std::span<const Pose2> poses) {
    std::vector<Eigen::Vector2d> p;
    p.reserve(poses.size());
    for (const Pose2& pose : poses) p.emplace_back(pose.x, pose.y);
    return p;
  };
  return motion::fit_planar_transform(positions(from), positions(to));
}

double ate_rmse(std::span<const Pose2> estimate, std::span<const Pose2> truth) {
  if (estimate.empty()) return NAN;
  const motion::PlanarTransform t = align_se2(estimate, truth);
  const double c = std::cos(t.angle), s = std::sin(t.angle);
  double sum = 0.0;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    const double ex = c * estimate[k].x - s * estimate[k].y + t.x - truth[k].x;
    const double ey = s * estimate[k].x + c * estimate[k].y + t.y - truth[k].y;
    sum += ex * ex + ey * ey;
  }
  return std::sqrt(sum / static_cast<double>(estimate.size()));
}

SegmentError relative_pose_error(std::span<const Pose2> estimate, std::span<const Pose2> truth,
                                 double length) {
  std::vector<double> distance(truth.size(), 0.0);
  for (std::size_t k = 1; k < truth.size(); ++k) {
    distance[k] =
        distance[k - 1] + std::hypot(truth[k].x - truth[k - 1].x, truth[k].y - truth[k - 1].y);
  }
  SegmentError error;
  error.length = length;
  double translation = 0.0, rotation = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    j = std::max(j, i);
    while (j < truth.size() && distance[j] - distance[i] < length) ++j;
    if (j == truth.size()) break;
    const Pose2 gt = relative_pose(truth[i], truth[j]),
                est = relative_pose(estimate[i], estimate[j]);
    // E = gt^-1 est: its translation is R(-gt.yaw) (est.t - gt.t).
    const double c = std::cos(gt.yaw), s = std::sin(gt.yaw);
    const double dx = est.x - gt.x, dy = est.y - gt.y;
    translation += std::hypot(c * dx + s * dy, -s * dx + c * dy);
    rotation += std::abs(wrap_angle(est.yaw - gt.yaw));
    ++error.segments;
  }
  if (error.segments > 0) {
    const double n = static_cast<double>(error.segments);
    error.t_rel = 100.0 * translation / n / length;
    error.r_rel = kDegrees * rotation / n / length;
  }
  return error;
}

TrajectoryScore score_trajectory(std::span<const Pose2> estimate,
                                 std::span<const VehicleSample> truth,
                                 std::span<const double> lengths) {
  TrajectoryScore score;
  score.poses = estimate.size();
  std::vector<Pose2> paired_estimate, paired_truth;
  for (const Pose2& p : estimate) {
    Pose2 t;
    if (!interpolate_vehicle_pose(truth, p.stamp, t)) continue;
    paired_estimate.push_back(p);
    paired_truth.push_back(t);
  }
  score.scored = paired_truth.size();
  for (std::size_t k = 1; k < paired_truth.size(); ++k) {
    score.truth_length += std::hypot(paired_truth[k].x - paired_truth[k - 1].x,
                                     paired_truth[k].y - paired_truth[k - 1].y);
  }
  for (const double length : lengths) {
    score.rpe.push_back(relative_pose_error(paired_estimate, paired_truth, length));
  }
  if (paired_truth.size() < 2) return score;
  score.ate_rmse = ate_rmse(paired_estimate, paired_truth);
  // Start the estimate at the truth's first pose: the end is then off by the drift.
  const Pose2 end = relative_pose(paired_estimate.front(), paired_estimate.back());
  const Pose2& start = paired_truth.front();
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  score.end_error = std::hypot(start.x + c * end.x - s * end.y - paired_truth.back().x,
                               start.y + s * end.x + c * end.y - paired_truth.back().y);
  score.drift = score.truth_length > 0.0 ? 100.0 * score.end_error / score.truth_length : NAN;
  return score;
}

double pose_speed(std::span<const VehicleSample> truth, double stamp) {
  motion::Pose2 before, after;
  if (!interpolate_vehicle_pose(truth, stamp - kPoseSpeedHalfWindow, before) ||
      !interpolate_vehicle_pose(truth, stamp + kPoseSpeedHalfWindow, after)) {
    return NAN;
  }
  return std::hypot(after.x - before.x, after.y - before.y) / (2.0 * kPoseSpeedHalfWindow);
}

ClockOffset estimate_clock_offset(std::span<const motion::BodyEstimate> body,
                                  std::span<const VehicleSample> truth) {
  if (truth.empty()) return {};
  // Rows whose pose speed exists at every shift of the search.
  const double margin = kClockOffsetRange + kPoseSpeedHalfWindow;
  std::vector<double> stamps, speeds;
  for (const motion::BodyEstimate& e : body) {
    if (!e.usable() || e.stamp - margin < truth.front().pose.stamp ||
        e.stamp + margin > truth.back().pose.stamp) {
      continue;
    }
    stamps.push_back(e.stamp);
    speeds.push_back(std::hypot(e.motion.linear.x(), e.motion.linear.y()));
  }
  return minimise_over_shifts(stamps.size(), [&](double shift) {
    double sum = 0.0;
    for (std::size_t i = 0; i < stamps.size(); ++i)
      sum += std::pow(speeds[i] - pose_speed(truth, stamps[i] + shift), 2);
    return sum / static_cast<double>(stamps.size());
  });
}

namespace {

// The truth's speed column at `stamp`, linear between the samples k and k + 1 (bracket()).
double column_speed(std::span<const VehicleSample> truth, std::size_t k, double a) {
  const VehicleSample& s0 = truth[k];
  const VehicleSample& s1 = truth[std::min(k + 1, truth.size() - 1)];
  return s0.speed + a * (s1.speed - s0.speed);
}

}  // namespace

std::vector<SpeedError> speed_errors(std::span<const motion::BodyEstimate> body,
                                     std::span<const VehicleSample> truth) {
  std::vector<SpeedError> out;
  for (const motion::BodyEstimate& e : body) {
    if (!e.usable()) continue;
    std::size_t k = 0;
    double a = 0.0;
    if (!bracket(truth, e.stamp, k, a)) continue;
    const double estimated_speed = std::hypot(e.motion.linear.x(), e.motion.linear.y());
    out.push_back({e.stamp, estimated_speed - column_speed(truth, k, a),
                   estimated_speed - pose_speed(truth, e.stamp)});
  }
  return out;
}

RmseDifference compare_speed(std::span<const SpeedError> a, std::span<const SpeedError> b,
                             double SpeedError::*reference, double block_seconds,
                             double confidence) {
  // One time line: every stamp of either, each with the squared errors it has (NaN: none).
  struct Step {
    double stamp;
    double a = NAN, b = NAN;
  };
  std::vector<Step> steps;
  for (const SpeedError& e : a) steps.push_back({e.stamp, e.*reference * (e.*reference), NAN});
  for (const SpeedError& e : b) steps.push_back({e.stamp, NAN, e.*reference * (e.*reference)});
  std::stable_sort(steps.begin(), steps.end(),
                   [](const Step& x, const Step& y) { return x.stamp < y.stamp; });
  // A row of b at a stamp of a's is the same step: resampled together, always.
  std::vector<Step> merged;
  for (const Step& step : steps) {
    if (!merged.empty() && merged.back().stamp == step.stamp && std::isnan(merged.back().b) &&
        std::isnan(step.a)) {
      merged.back().b = step.b;
    } else {
      merged.push_back(step);
    }
  }
  RmseDifference out;
  if (merged.empty()) return out;
  const double span = merged.back().stamp - merged.front().stamp;
  BootstrapOptions options;
  options.confidence = confidence;
  options.block_length =
      span > 0.0 ? std::max<std::size_t>(
                       1, static_cast<std::size_t>(std::lround(
                              block_seconds * static_cast<double>(merged.size()) / span)))
                 : 1;
  // RMSE(a) - RMSE(b) over the drawn steps.
  const auto difference = [&](std::span<const std::size_t> drawn) {
    double sa = 0.0, sb = 0.0;
    std::size_t na = 0, nb = 0;
    for (const std::size_t i : drawn) {
      if (std::isfinite(merged[i].a)) {
        sa += merged[i].a;
        ++na;
      }
      if (std::isfinite(merged[i].b)) {
        sb += merged[i].b;
        ++nb;
      }
    }
    return na > 0 && nb > 0
               ? std::sqrt(sa / static_cast<double>(na)) - std::sqrt(sb / static_cast<double>(nb))
               : NAN;
  };
  std::vector<std::size_t> all(merged.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  out.value = difference(all);
  // Fewer than kMinSpeedBootstrapBlocks blocks cannot be resampled into another drive.
  if (!(span >= kMinSpeedBootstrapBlocks * block_seconds)) return out;
  const BootstrapInterval interval = moving_block_bootstrap(merged.size(), difference, options);
  out.low = interval.low;
  out.high = interval.high;
  return out;
}

namespace {

// An estimated speed against one reference speed: the sums that give its RMSE, its least-squares
// scale (estimated = (1 + scale) x reference) and the RMSE left after that scale.
struct SpeedSums {
  std::size_t n = 0;
  double error = 0.0;                                    // sum (e - r)^2
  double estimated = 0.0, cross = 0.0, reference = 0.0;  // sum e^2, e r, r^2

  void add(double e, double r) {
    ++n;
    error += (e - r) * (e - r);
    estimated += e * e;
    cross += e * r;
    reference += r * r;
  }
  double rmse() const { return n > 0 ? std::sqrt(error / static_cast<double>(n)) : NAN; }
  double scale_percent() const {
    return n > 0 && reference > 0.0 ? 100.0 * (cross / reference - 1.0) : NAN;
  }
  double rmse_without_scale() const {
    if (n == 0 || !(reference > 0.0)) return NAN;
    return std::sqrt(std::max(0.0, estimated - cross * cross / reference) / static_cast<double>(n));
  }
};

}  // namespace

BodyMotionScore score_body_motion(std::span<const motion::BodyEstimate> body,
                                  std::span<const VehicleSample> truth) {
  BodyMotionScore score;
  score.rows = body.size();
  double lateral = 0.0, yaw_rate = 0.0;
  SpeedSums speed, speed_vs_poses;
  for (const motion::BodyEstimate& e : body) {
    if (!e.usable()) continue;
    ++score.usable;
    std::size_t k = 0;
    double a = 0.0;
    if (!bracket(truth, e.stamp, k, a)) continue;
    const VehicleSample& s0 = truth[k];
    const VehicleSample& s1 = truth[std::min(k + 1, truth.size() - 1)];
    const double true_speed = column_speed(truth, k, a);
    const double true_yaw_rate = s0.yaw_rate + a * (s1.yaw_rate - s0.yaw_rate);
    const double estimated_speed = std::hypot(e.motion.linear.x(), e.motion.linear.y());
    speed.add(estimated_speed, true_speed);
    if (const double from_poses = pose_speed(truth, e.stamp); std::isfinite(from_poses)) {
      speed_vs_poses.add(estimated_speed, from_poses);
    }
    lateral += std::pow(e.motion.linear.y(), 2);
    yaw_rate += std::pow(e.motion.angular.z() - true_yaw_rate, 2);
    ++score.scored;
  }
  score.coverage =
      score.rows > 0 ? static_cast<double>(score.usable) / static_cast<double>(score.rows) : 0.0;
  if (score.scored > 0) {
    const double n = static_cast<double>(score.scored);
    score.lateral_rmse = std::sqrt(lateral / n);
    score.yaw_rate_rmse = std::sqrt(yaw_rate / n);
  }
  score.speed_rmse = speed.rmse();
  score.speed_scale = speed.scale_percent();
  score.speed_rmse_without_scale = speed.rmse_without_scale();
  score.pose_speed_scored = speed_vs_poses.n;
  score.pose_speed_rmse = speed_vs_poses.rmse();
  score.pose_speed_scale = speed_vs_poses.scale_percent();
  score.pose_speed_rmse_without_scale = speed_vs_poses.rmse_without_scale();
  const ClockOffset clock = estimate_clock_offset(body, truth);
  score.clock_offset = clock.offset;
  score.clock_offset_speed_rmse = clock.rmse;
  return score;
}

namespace {

// Missing values follow the one rule of rave/io/number_format.hpp.
using io::json_number;
using io::text_number;

}  // namespace

std::string format_trajectory_table(const TrajectoryScore& s) {
  std::string text = "poses " + std::to_string(s.scored) + " of " + std::to_string(s.poses) +
                     " scored, truth path " + text_number(s.truth_length, "%.1f") + " m\n";
  text += "ATE rmse   " + text_number(s.ate_rmse, "%.3f") + " m\n";
  text += "drift      " + text_number(s.drift, "%.2f") + " % (end error " +
          text_number(s.end_error, "%.2f") + " m)\n";
  text += "RPE  L [m]  segments  t_rel [%]  r_rel [deg/m]\n";
  for (const SegmentError& e : s.rpe) {
    char line[96];
    std::snprintf(line, sizeof line, "     %5.0f  %8zu  %9s  %13s\n", e.length, e.segments,
                  text_number(e.t_rel, "%.3f").c_str(), text_number(e.r_rel, "%.4f").c_str());
    text += line;
  }
  return text;
}

std::string format_trajectory_json(const TrajectoryScore& s) {
  std::string text = "{\"poses\": " + std::to_string(s.poses) +
                     ", \"scored\": " + std::to_string(s.scored) +
                     ", \"truth_length_m\": " + json_number(s.truth_length) +
                     ", \"ate_rmse_m\": " + json_number(s.ate_rmse) +
                     ", \"end_error_m\": " + json_number(s.end_error) +
                     ", \"drift_percent\": " + json_number(s.drift) + ", \"rpe\": [";
  for (std::size_t k = 0; k < s.rpe.size(); ++k) {
    const SegmentError& e = s.rpe[k];
    text += std::string(k ? ", " : "") + "{\"length_m\": " + json_number(e.length) +
            ", \"segments\": " + std::to_string(e.segments) +
            ", \"t_rel_percent\": " + json_number(e.t_rel) +
            ", \"r_rel_deg_per_m\": " + json_number(e.r_rel) + "}";
  }
  return text + "]}\n";
}

std::string format_body_motion_table(const BodyMotionScore& s) {
  return "rows " + std::to_string(s.rows) + ", usable " + std::to_string(s.usable) + ", scored " +
         std::to_string(s.scored) + ", coverage " + text_number(100.0 * s.coverage, "%.1f") +
         " %\n" + "speed rmse      " + text_number(s.speed_rmse, "%.4f") + " m/s\n" +
         "  vs the poses  " + text_number(s.pose_speed_rmse, "%.4f") + " m/s\n" +
         "speed scale     " + text_number(s.speed_scale, "%+.2f") + " % (rmse without it " +
         text_number(s.speed_rmse_without_scale, "%.4f") + " m/s)\n" + "  vs the poses  " +
         text_number(s.pose_speed_scale, "%+.2f") + " % (rmse without it " +
         text_number(s.pose_speed_rmse_without_scale, "%.4f") + " m/s)\n" + "lateral rmse    " +
         text_number(s.lateral_rmse, "%.4f") + " m/s\n" + "yaw rate rmse   " +
         text_number(s.yaw_rate_rmse, "%.4f") + " rad/s\n" + "clock offset    " +
         text_number(s.clock_offset, "%+.3f") + " s (speed vs the poses " +
         text_number(s.clock_offset_speed_rmse, "%.4f") +
         " m/s with the stamps moved by it; a rig's time_offset)\n";
}

std::string format_body_motion_json(const BodyMotionScore& s) {
  return "{\"rows\": " + std::to_string(s.rows) + ", \"usable\": " + std::to_string(s.usable) +
         ", \"scored\": " + std::to_string(s.scored) +
         ", \"coverage\": " + json_number(s.coverage) +
         ", \"speed_rmse\": " + json_number(s.speed_rmse) +
         ", \"pose_speed_rmse\": " + json_number(s.pose_speed_rmse) +
         ", \"speed_scale_percent\": " + json_number(s.speed_scale) +
         ", \"speed_rmse_without_scale\": " + json_number(s.speed_rmse_without_scale) +
         ", \"pose_speed_scale_percent\": " + json_number(s.pose_speed_scale) +
         ", \"pose_speed_rmse_without_scale\": " + json_number(s.pose_speed_rmse_without_scale) +
         ", \"lateral_rmse\": " + json_number(s.lateral_rmse) +
         ", \"yaw_rate_rmse\": " + json_number(s.yaw_rate_rmse) +
         ", \"clock_offset_s\": " + json_number(s.clock_offset) +
         ", \"clock_offset_pose_speed_rmse\": " + json_number(s.clock_offset_speed_rmse) + "}\n";
}

}  // namespace rave
