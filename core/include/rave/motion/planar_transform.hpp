// rave/motion/planar_transform.hpp - a rigid motion of the plane and its least-squares fit.
//
// One closed form serves both of its users: the scan registration's ICP step (weighted, points
// of two radar clouds) and the trajectory score's alignment (unweighted, the positions of the
// estimated and the true poses, rave/eval/trajectory.hpp).
#pragma once

#include <Eigen/Core>
#include <span>

namespace rave::motion {

// p -> R(angle) p + (x, y).
struct PlanarTransform {
  double angle = 0.0;       // [rad]
  double x = 0.0, y = 0.0;  // [m]

  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
};

// The rotation and translation minimising sum_i w_i |R a_i + t - b_i|^2 (the 2-D Kabsch /
// Procrustes solution: the weighted centroids, then the angle of the summed dot and cross
// products). a and b pair up by index; `weights` empty means every w_i = 1. Needs a positive
// total weight.
PlanarTransform fit_planar_transform(std::span<const Eigen::Vector2d> a,
                                     std::span<const Eigen::Vector2d> b,
                                     std::span<const double> weights = {});

}  // namespace rave::motion
