// The yaw rate corrected by registered heading changes (rave/motion/heading_aid.hpp).
#include "rave/motion/heading_aid.hpp"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "option_checks.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/kinematics.hpp"
#include "rave/motion/trajectory_io.hpp"

namespace rave::motion {

void validate(const HeadingAidOptions& o) {
  detail::require_positive("heading aid", "key_spacing", o.key_spacing);
  detail::require_positive("heading aid", "interval", o.interval);
  detail::require_positive("heading aid", "cloud_span", o.cloud_span);
  detail::require_positive("heading aid", "static_band", o.static_band);
  detail::require_positive("heading aid", "max_angle_error", o.max_angle_error);
  detail::require_positive("heading aid", "max_step_gap", o.max_step_gap);
  detail::require_positive("heading aid", "angle_sigma", o.angle_sigma);
  detail::require_positive("heading aid", "drift_sigma", o.drift_sigma);
  detail::require_positive("heading aid", "correction_sigma", o.correction_sigma);
  detail::require_positive("heading aid", "knot_spacing", o.knot_spacing);
  const double keys = o.interval / o.key_spacing;
  if (keys < 0.5 || std::abs(keys - std::round(keys)) > 1e-9) {
    throw std::invalid_argument(
        "heading aid: interval: expected a whole multiple of key_spacing (" +
        std::to_string(o.key_spacing) + " s), found " + std::to_string(o.interval) + " s");
  }
  validate(o.registration);
}

namespace {

// The index of the last stamp <= t (0 when t comes before them all).
std::size_t last_at_or_before(std::span<const double> stamps, double t) {
  const auto after = std::upper_bound(stamps.begin(), stamps.end(), t);
  return after == stamps.begin() ? 0 : static_cast<std::size_t>(after - stamps.begin()) - 1;
}

// The usable steps of a body motion and their dead-reckoned poses, interpolated between steps.
class Track {
 public:
  explicit Track(std::span<const BodyEstimate> body) : poses_(integrate(body)) {
    for (const BodyEstimate& e : body) {
      if (!e.usable()) continue;
      stamps_.push_back(e.stamp);
      motion_.push_back(planar_motion(e));
    }
  }

  bool covers(double t) const {
    return stamps_.size() >= 2 && t >= stamps_.front() && t <= stamps_.back();
  }
  std::span<const double> stamps() const { return stamps_; }

  Pose2 pose(double t) const {
    const auto [k, f] = locate(t);
    const Pose2& a = poses_[k];
    const Pose2& b = poses_[k + 1];
    return {t, a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.yaw + f * (b.yaw - a.yaw)};
  }
  Eigen::Vector3d motion(double t) const {
    const auto [k, f] = locate(t);
    return motion_[k] + f * (motion_[k + 1] - motion_[k]);
  }
  // The longest time between consecutive usable steps that overlaps [from, to].
  double largest_gap(double from, double to) const {
    double gap = 0.0;
    for (std::size_t k = locate(from).first; k + 1 < stamps_.size() && stamps_[k] < to; ++k) {
      gap = std::max(gap, stamps_[k + 1] - stamps_[k]);
    }
    return gap;
  }

 private:
  // The step k with stamps_[k] <= t < stamps_[k + 1] (clamped to the ends) and the fraction.
  std::pair<std::size_t, double> locate(double t) const {
    const std::size_t k = std::min(last_at_or_before(stamps_, t), stamps_.size() - 2);
    const double span = stamps_[k + 1] - stamps_[k];
    const double f = span > 0.0 ? std::clamp((t - stamps_[k]) / span, 0.0, 1.0) : 0.0;
    return {k, f};
  }

  std::vector<Pose2> poses_;  // one per usable step (dead_reckoning.hpp)
  std::vector<double> stamps_;
  std::vector<Eigen::Vector3d> motion_;
};

// p (world) in the car frame of `frame`.
Eigen::Vector2d in_frame(const Pose2& frame, const Eigen::Vector2d& p) {
  return Eigen::Rotation2Dd(-frame.yaw) * (p - Eigen::Vector2d(frame.x, frame.y));
}

// The static detections of the scans within +-cloud_span of `key`, in the car frame at `key`.
std::vector<Eigen::Vector2d> cloud_at(double key, const Rig& rig, std::span<const RigScan> scans,
                                      const Track& track, const HeadingAidOptions& options) {
  std::vector<Eigen::Vector2d> cloud;
  const Pose2 key_pose = track.pose(key);
  auto it = std::lower_bound(scans.begin(), scans.end(), key - options.cloud_span,
                             [](const RigScan& s, double t) { return s.scan.stamp < t; });
  for (; it != scans.end() && it->scan.stamp <= key + options.cloud_span; ++it) {
    const Scan& scan = it->scan;
    if (!track.covers(scan.stamp)) continue;
    const RadarMount& mount = rig.radars[it->radar];
    const Eigen::Vector3d motion = track.motion(scan.stamp);
    const Pose2 pose = track.pose(scan.stamp);
    const Eigen::Rotation2Dd to_world(pose.yaw);
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Eigen::Vector2d p(scan.x[i], scan.y[i]);
      const double range = p.norm();
      if (!(range > 0.0)) continue;
      const double predicted = planar_doppler_row(mount, p / range).dot(motion);
      if (!(std::abs(scan.doppler[i] - predicted) <= options.static_band)) continue;
      const Eigen::Vector2d car =
          (mount.rotation * Eigen::Vector3d(p.x(), p.y(), 0.0) + mount.translation).head<2>();
      const Eigen::Vector2d world = to_world * car + Eigen::Vector2d(pose.x, pose.y);
      cloud.push_back(in_frame(key_pose, world));
    }
  }
  return cloud;
}

}  // namespace

std::vector<HeadingChange> measure_heading_changes(const Rig& rig, std::span<const RigScan> scans,
                                                   std::span<const BodyEstimate> body,
                                                   const HeadingAidOptions& options) {
  validate(options);
  const Track track(body);
  std::vector<HeadingChange> changes;
  if (track.stamps().size() < 2) return changes;
  const double first = track.stamps().front() + options.cloud_span;
  const double last = track.stamps().back() - options.cloud_span;
  const auto keys_apart =
      static_cast<std::size_t>(std::llround(options.interval / options.key_spacing));
  std::vector<double> keys;
  for (double key = first; key <= last; key = first + keys.size() * options.key_spacing) {
    keys.push_back(key);
  }
  std::vector<std::vector<Eigen::Vector2d>> clouds;
  clouds.reserve(keys.size());
  for (double key : keys) clouds.push_back(cloud_at(key, rig, scans, track, options));
  for (std::size_t k = keys_apart; k < keys.size(); ++k) {
    const double from = keys[k - keys_apart], to = keys[k];
    if (track.largest_gap(from, to) > options.max_step_gap) continue;
    const Pose2 start = relative_pose(track.pose(from), track.pose(to));
    const PlanarTransform initial{start.yaw, start.x, start.y};
    // The later cloud onto the earlier: the transform is the pose at `to` in the frame at `from`.
    const auto registration =
        register_clouds(clouds[k], clouds[k - keys_apart], initial, options.registration);
    if (!registration) continue;
    HeadingChange change{from, to, registration->transform.angle, initial.angle,
                         registration->matches};
    if (!(std::abs(change.measured - change.predicted) <= options.max_angle_error)) continue;
    changes.push_back(change);
  }
  return changes;
}

namespace {

// The correction c(t) is piecewise linear between knots `spacing` apart from `origin`: c(t) =
// sum_j c_j hat_j(t). Each weight below is (knot j, value of hat_j).
struct Knots {
  double origin = 0.0, spacing = 1.0;
  std::size_t count = 0;

  // The two knots around t and their weights (clamped to the ends).
  std::array<std::pair<std::size_t, double>, 2> at(double t) const {
    const double u = std::clamp((t - origin) / spacing, 0.0, static_cast<double>(count - 1));
    const auto j = std::min(static_cast<std::size_t>(u), count - 2);
    const double f = u - static_cast<double>(j);
    return {{{j, 1.0 - f}, {j + 1, f}}};
  }
};

}  // namespace

std::vector<BodyEstimate> correct_yaw_rate(std::span<const BodyEstimate> body,
                                           std::span<const HeadingChange> changes,
                                           const HeadingAidOptions& options) {
  validate(options);
  std::vector<BodyEstimate> out(body.begin(), body.end());
  std::vector<std::size_t> usable;  // indices into out
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].usable()) usable.push_back(i);
  }
  if (changes.empty() || usable.size() < 2) return out;
  std::vector<double> stamps(usable.size());
  for (std::size_t k = 0; k < usable.size(); ++k) stamps[k] = out[usable[k]].stamp;
  Knots knots{stamps.front(), options.knot_spacing};
  knots.count = static_cast<std::size_t>((stamps.back() - stamps.front()) / knots.spacing) + 2;
  const auto n = static_cast<Eigen::Index>(knots.count);

  // Normal equations H c = g of the header's least squares (H is banded: a change spans a few
  // knots). The prior and the random walk between neighbouring knots:
  std::vector<Eigen::Triplet<double>> h;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  const double prior = 1.0 / (options.correction_sigma * options.correction_sigma);
  const double walk = 1.0 / (options.drift_sigma * options.drift_sigma * knots.spacing);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double neighbours = (j > 0) + (j + 1 < n);
    h.emplace_back(j, j, prior + walk * neighbours);
    if (j + 1 < n) {
      h.emplace_back(j, j + 1, -walk);
      h.emplace_back(j + 1, j, -walk);
    }
  }
  // Each change: the heading is the integral of the (Euler) yaw rate, so step k's correction
  // c(t_k) acts over [t_k, t_k+1]: the change over [from, to] sums c(t_k) |[t_k, t_k+1] & [from,
  // to]|, a row over the knots around those steps.
  const double weight = 1.0 / (options.angle_sigma * options.angle_sigma);
  std::map<std::size_t, double> row;
  for (const HeadingChange& change : changes) {
    row.clear();
    for (std::size_t k = last_at_or_before(stamps, change.from);
         k + 1 < stamps.size() && stamps[k] < change.to; ++k) {
      const double overlap = std::min(stamps[k + 1], change.to) - std::max(stamps[k], change.from);
      if (!(overlap > 0.0)) continue;
      for (const auto& [j, hat] : knots.at(stamps[k])) row[j] += overlap * hat;
    }
    const double residual = change.measured - change.predicted;
    for (const auto& [i, a] : row) {
      g[static_cast<Eigen::Index>(i)] += weight * a * residual;
      for (const auto& [j, b] : row) h.emplace_back(i, j, weight * a * b);
    }
  }
  Eigen::SparseMatrix<double> normal(n, n);
  normal.setFromTriplets(h.begin(), h.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  // The prior makes H positive definite; a failure would be a non-finite input.
  if (solver.info() != Eigen::Success) return out;
  const Eigen::VectorXd c = solver.solve(g);
  if (!c.allFinite()) return out;
  for (std::size_t k = 0; k < usable.size(); ++k) {
    double correction = 0.0;
    for (const auto& [j, hat] : knots.at(stamps[k]))
      correction += hat * c[static_cast<Eigen::Index>(j)];
    out[usable[k]].motion.angular.z() += correction;
  }
  return out;
}

std::vector<BodyEstimate> aid_heading(const Rig& rig, std::span<const RigScan> scans,
                                      std::span<const BodyEstimate> body,
                                      const HeadingAidOptions& options,
                                      std::vector<HeadingChange>* changes) {
  const std::vector<HeadingChange> measured = measure_heading_changes(rig, scans, body, options);
  if (changes != nullptr) *changes = measured;
  return correct_yaw_rate(body, measured, options);
}

}  // namespace rave::motion
