// Planar ICP between two point clouds (rave/motion/scan_registration.hpp).
#include "rave/motion/scan_registration.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "option_checks.hpp"

namespace rave::motion {

void validate(const RegistrationOptions& o) {
  if (o.iterations < 1) {
    throw std::invalid_argument("scan registration: iterations: expected at least 1, found " +
                                std::to_string(o.iterations));
  }
  detail::require_positive("scan registration", "start_gate", o.start_gate);
  detail::require_positive("scan registration", "end_gate", o.end_gate);
  detail::require_positive("scan registration", "huber", o.huber);
  if (o.end_gate > o.start_gate) {
    throw std::invalid_argument("scan registration: end_gate: expected at most start_gate (" +
                                std::to_string(o.start_gate) + "), found " +
                                std::to_string(o.end_gate));
  }
  if (!(o.min_match_share >= 0.0 && o.min_match_share <= 1.0)) {
    throw std::invalid_argument(
        "scan registration: min_match_share: expected a number in [0, 1], found " +
        std::to_string(o.min_match_share));
  }
  if (o.min_matches < 2) {
    throw std::invalid_argument("scan registration: min_matches: expected at least 2, found " +
                                std::to_string(o.min_matches));
  }
}

namespace {

// The target's points bucketed in square cells of the widest gate over their bounding box: the
// nearest point within a gate is in the query's cell or one of its eight neighbours.
class Grid {
 public:
  Grid(std::span<const Eigen::Vector2d> points, double gate) : points_(points) {
    Eigen::Vector2d lo = points[0], hi = points[0];
    for (const Eigen::Vector2d& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    // Cells of at least the gate; wider when the cloud spans more than 1024 of them on a side,
    // so that a stray far point cannot make the grid huge.
    cell_ = std::max(gate, (hi - lo).maxCoeff() / 1024.0);
    origin_ = lo;
    columns_ = static_cast<long>((hi.x() - lo.x()) / cell_) + 1;
    rows_ = static_cast<long>((hi.y() - lo.y()) / cell_) + 1;
    // Counting sort of the points by cell: cell c holds order_[start_[c] .. start_[c + 1]).
    start_.assign(static_cast<std::size_t>(columns_ * rows_) + 1, 0);
    for (const Eigen::Vector2d& p : points) ++start_[index(p) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(points.size());
    std::vector<std::size_t> next(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) order_[next[index(points[i])]++] = i;
  }

  // The nearest point to q closer than `gate` (<= the cell size), or none (returns false).
  bool nearest(const Eigen::Vector2d& q, double gate, std::size_t& best, double& distance) const {
    const long cx = static_cast<long>(std::floor((q.x() - origin_.x()) / cell_));
    const long cy = static_cast<long>(std::floor((q.y() - origin_.y()) / cell_));
    double best_squared = gate * gate;
    bool found = false;
    for (long y = std::max(cy - 1, 0L); y <= std::min(cy + 1, rows_ - 1); ++y) {
      for (long x = std::max(cx - 1, 0L); x <= std::min(cx + 1, columns_ - 1); ++x) {
        const auto c = static_cast<std::size_t>(y * columns_ + x);
        for (std::size_t k = start_[c]; k < start_[c + 1]; ++k) {
          const double d = (points_[order_[k]] - q).squaredNorm();
          if (d < best_squared) {
            best_squared = d;
            best = order_[k];
            found = true;
          }
        }
      }
    }
    distance = std::sqrt(best_squared);
    return found;
  }

 private:
  std::size_t index(const Eigen::Vector2d& p) const {
    const auto cx = static_cast<long>((p.x() - origin_.x()) / cell_);
    const auto cy = static_cast<long>((p.y() - origin_.y()) / cell_);
    return static_cast<std::size_t>(cy * columns_ + cx);
  }

  std::span<const Eigen::Vector2d> points_;
  double cell_ = 1.0;
  Eigen::Vector2d origin_;
  long columns_ = 0, rows_ = 0;
  std::vector<std::size_t> start_, order_;
};

}  // namespace

std::optional<Registration> register_clouds(std::span<const Eigen::Vector2d> source,
                                            std::span<const Eigen::Vector2d> target,
                                            const PlanarTransform& initial,
                                            const RegistrationOptions& options) {
  if (source.size() < options.min_matches || target.size() < options.min_matches) {
    return std::nullopt;
  }
  const Grid grid(target, options.start_gate);
  std::vector<Eigen::Vector2d> from, to;
  std::vector<double> weight;
  Registration out{initial, 0};
  // The gate steps down geometrically from start_gate to end_gate in kGateSteps steps, each
  // step taken only once the transform has stopped moving at the current gate: a gate narrowed
  // while the rotation is still off loses the far points' true pairs and leaves the answer
  // biased towards the start.
  constexpr int kGateSteps = 4;
  int step = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const double gate = options.start_gate *
                        std::pow(options.end_gate / options.start_gate, double(step) / kGateSteps);
    from.clear();
    to.clear();
    weight.clear();
    for (const Eigen::Vector2d& p : source) {
      std::size_t j = 0;
      double d = 0.0;
      if (!grid.nearest(out.transform.apply(p), gate, j, d)) continue;
      from.push_back(p);
      to.push_back(target[j]);
      weight.push_back(d > options.huber ? options.huber / d : 1.0);
    }
    out.matches = from.size();
    if (out.matches < options.min_matches) return std::nullopt;
    const PlanarTransform next = fit_planar_transform(from, to, weight);
    // Settled: moved less than 1e-4 rad (a thirtieth of a registration's error) and 1 cm.
    const bool settled = std::abs(next.angle - out.transform.angle) < 1e-4 &&
                         std::abs(next.x - out.transform.x) < 1e-2 &&
                         std::abs(next.y - out.transform.y) < 1e-2;
    out.transform = next;
    if (settled && step == kGateSteps) break;
    if (settled) ++step;
  }
  // Still at a wider gate when the budget ran out: clouds that do not fit together wander there,
  // and a wide gate pairs a good share of any two clouds. (At the narrow gate a transform may
  // keep alternating between two pairings 1e-4 rad apart; that is an answer.)
  if (step < kGateSteps) return std::nullopt;
  if (static_cast<double>(out.matches) <
      options.min_match_share * static_cast<double>(source.size())) {
    return std::nullopt;
  }
  return out;
}

}  // namespace rave::motion
