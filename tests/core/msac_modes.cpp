#include "msac_modes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>

#include "rave/sdk/random.hpp"

namespace rave::test {
namespace {

// The unit direction of each detection, computed once per scan: the search visits each detection
// some 450 times. Plain arrays in that loop, not Eigen: an Eigen function used here and in a test
// file is one symbol, and the linker may keep the test's unoptimised copy of it.
using Direction = std::array<double, 3>;
std::vector<Direction> unit_directions(const Scan& scan) {
  std::vector<Direction> r(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d u = Eigen::Vector3d(scan.x[i], scan.y[i], scan.z[i]).normalized();
    r[i] = {u.x(), u.y(), u.z()};
  }
  return r;
}

Direction plain(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// LS fit of the detections in `members`, with covariance s^2 (A^T A)^-1.
template <class Members>
Mode fit(const Scan& scan, const std::vector<Direction>& r, const Members& members, double scale) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (uint32_t i : members) {
    const Eigen::Vector3d u(r[i][0], r[i][1], r[i][2]);
    normal += u * u.transpose();
    rhs -= u * scan.doppler[i];
  }
  Mode m;
  m.velocity = normal.ldlt().solve(rhs);
  m.covariance = scale * scale * normal.inverse();
  m.inliers = static_cast<uint32_t>(std::size(members));
  return m;
}

// Detection i's squared residual under v, in units of s.
double z2(const Scan& scan, const std::vector<Direction>& r, uint32_t i, const Direction& v,
          double s) {
  const double z = (scan.doppler[i] + (r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])) / s;
  return z * z;
}

}  // namespace

std::vector<Mode> msac_modes(const Scan& scan, double sigma_d, double sigma_theta, uint64_t seed) {
  const std::vector<Direction> r = unit_directions(scan);
  const auto band = [&](const Eigen::Vector3d& v) {
    return std::sqrt(sigma_d * sigma_d + v.squaredNorm() * sigma_theta * sigma_theta);
  };
  sdk::SplitMix64 rng(seed);
  std::vector<uint32_t> left(scan.size());
  for (uint32_t i = 0; i < left.size(); ++i) left[i] = i;
  std::vector<Mode> modes;
  while (modes.size() < 3 && left.size() >= 12) {
    double best_cost = INFINITY;
    Eigen::Vector3d best_velocity = Eigen::Vector3d::Zero();
    for (int it = 0; it < 150; ++it) {
      uint32_t pick[3];
      sdk::sample_distinct(rng, static_cast<uint32_t>(left.size()), 3, pick);
      const uint32_t sample[3] = {left[pick[0]], left[pick[1]], left[pick[2]]};
      const Mode h = fit(scan, r, sample, 1.0);
      if (!h.velocity.allFinite()) continue;
      const double s = band(h.velocity);
      const Direction v = plain(h.velocity);
      double cost = 0.0;
      for (uint32_t i : left) cost += std::min(z2(scan, r, i, v, s), 9.0);
      if (cost < best_cost) best_cost = cost, best_velocity = h.velocity;
    }
    if (!std::isfinite(best_cost)) break;  // no sample gave a velocity
    std::vector<uint32_t> best;            // the best hypothesis' consensus
    const Direction best_v = plain(best_velocity);
    const double best_s = band(best_velocity);
    for (uint32_t i : left) {
      if (z2(scan, r, i, best_v, best_s) < 9.0) best.push_back(i);
    }
    if (best.size() < 12) break;
    Mode m = fit(scan, r, best, 1.0);
    const double s = band(m.velocity);
    m = fit(scan, r, best, s);
    m.log_likelihood = 0.0;
    const Direction mode_v = plain(m.velocity);
    for (uint32_t i = 0; i < scan.size(); ++i)
      m.log_likelihood -= 0.5 * std::min(z2(scan, r, i, mode_v, s), 9.0);
    modes.push_back(m);
    std::vector<uint32_t> rest;
    std::set_difference(left.begin(), left.end(), best.begin(), best.end(),
                        std::back_inserter(rest));
    left = std::move(rest);
  }
  return modes;
}

}  // namespace rave::test
