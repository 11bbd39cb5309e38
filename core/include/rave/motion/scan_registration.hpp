// rave/motion/scan_registration.hpp - the rigid planar motion between two clouds of static
// points: iterative closest points (Besl and McKay 1992) with a shrinking correspondence gate.
//
// Each iteration pairs every source point, moved by the current transform, with its nearest
// target point within the gate, down-weights pairs farther apart than `huber` (w = huber / d),
// and solves the weighted planar Procrustes problem in closed form. The gate narrows from
// start_gate to end_gate in four geometric steps, each taken once the transform has settled at
// the current gate (moved less than 1e-4 rad and 1 cm); it stops when it settles at end_gate or
// after `iterations`. A wide gate first, so that a start a degree or a metre off still finds its
// pairs; narrowing only once settled, because a gate narrowed while the rotation is still off
// drops the far points' true pairs and leaves the answer biased towards the start (by a quarter
// of a 0.02 rad start error with a fixed schedule of 12 iterations on the recorded rigs; by
// 1 % with this one).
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

#include "rave/motion/planar_transform.hpp"

namespace rave::motion {

struct RegistrationOptions {
  int iterations = 40;           // at most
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
// iteration finds fewer than options.min_matches pairs, when it has not reached end_gate within
// options.iterations, or when the last iteration pairs fewer than min_match_share.
std::optional<Registration> register_clouds(std::span<const Eigen::Vector2d> source,
                                            std::span<const Eigen::Vector2d> target,
                                            const PlanarTransform& initial,
                                            const RegistrationOptions& options = {});

}  // namespace rave::motion
