// A rigid motion of the plane and its least-squares fit (rave/motion/planar_transform.hpp).
#include "rave/motion/planar_transform.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace rave::motion {

Eigen::Vector2d PlanarTransform::apply(const Eigen::Vector2d& p) const {
  return Eigen::Rotation2Dd(angle) * p + Eigen::Vector2d(x, y);
}

PlanarTransform fit_planar_transform(std::span<const Eigen::Vector2d> a,
                                     std::span<const Eigen::Vector2d> b,
                                     std::span<const double> weights) {
  auto weight = [&](std::size_t i) { return weights.empty() ? 1.0 : weights[i]; };
  double total = 0.0;
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    total += weight(i);
    ca += weight(i) * a[i];
    cb += weight(i) * b[i];
  }
  ca /= total;
  cb /= total;
  double cosine = 0.0, sine = 0.0;  // sum of w (a . b) and w (a x b), centred
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector2d p = a[i] - ca, q = b[i] - cb;
    cosine += weight(i) * p.dot(q);
    sine += weight(i) * (p.x() * q.y() - p.y() * q.x());
  }
  PlanarTransform t;
  t.angle = std::atan2(sine, cosine);
  const Eigen::Vector2d shift = cb - Eigen::Rotation2Dd(t.angle) * ca;
  t.x = shift.x();
  t.y = shift.y();
  return t;
}

}  // namespace rave::motion
