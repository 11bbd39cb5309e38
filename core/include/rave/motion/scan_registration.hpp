// rave/motion/scan_registration.hpp - the rigid planar motion between two clouds of static
// points: iterative closest points (Besl and McKay 1992) with a shrinking correspondence gate.
//
// Each iteration pairs every source point, moved by the current transform, with its nearest
// target point within the gate, down-weights pairs farther apart than `huber` (w = huber / d),
// and solves the weighted planar Procrustes problem in closed form. The gate shrinks
// geometrically from start_gate to end_gate over the first half of the iterations: a wide gate
// first, so that a start a few metres or a degree off still finds its pairs, then a narrow one,
// so that the neighbours of a point do not pull it. It stops early once the gate is narrow and
// an iteration moves the transform by less than 1e-6 rad and 0.1 mm.
//
// Why it is here: a radar's detections of static objects (poles, parked cars, walls) come back at
// the same places scan after scan (nuScenes' ARS408: the nearest detection of another scan 0.5 to
// 2 s later is a median 0.13-0.19 m away, in the world frame of the truth's poses), so the heading
// change between two clouds of them is known to about 0.003 rad over 1 s (heading_aid.hpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>

namespace rave::motion {

// p -> R(angle) p + (x, y).
struct PlanarTransform {
  double angle = 0.0;       // [rad]
  double x = 0.0, y = 0.0;  // [m]

  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
};

struct RegistrationOptions {
  int iterations = 12;
  double start_gate = 2.0;       // [m]
  double end_gate = 0.5;         // [m]
  double huber = 0.3;            // [m]
  std::size_t min_matches = 30;  // fewer pairs in any iteration: no registration
  // Nor when the last iteration pairs fewer than this share of the source: clouds of unrelated
  // points pair a few by chance (the recorded rigs' clouds pair 33-52 % within 0.5 m).
  double min_match_share = 0.15;
};

// Throws std::invalid_argument naming the bad field.
void validate(const RegistrationOptions& options);

struct Registration {
  PlanarTransform transform;  // target ~ transform(source)
  std::size_t matches = 0;    // pairs in the last iteration
};

// The transform that moves `source` onto `target`, starting from `initial`; nullopt when an
// iteration finds fewer than options.min_matches pairs or the last fewer than min_match_share.
std::optional<Registration> register_clouds(std::span<const Eigen::Vector2d> source,
                                            std::span<const Eigen::Vector2d> target,
                                            const PlanarTransform& initial,
                                            const RegistrationOptions& options = {});

}  // namespace rave::motion
