#include "rave/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rave/sdk/random.hpp"

namespace rave::synthetic {

LabeledScan make_scan(const ScanSpec& spec) {
  sdk::SplitMix64 rng(spec.seed);
  LabeledScan out;
  out.velocity = spec.velocity;
  if (spec.dimensions == 2) out.velocity.z() = 0.0;
  Scan& s = out.scan;
  const uint32_t n = spec.detections;
  s.reserve(n);
  const auto n_outliers = static_cast<uint32_t>(std::lround(spec.outlier_fraction * n));
  const double deg = std::numbers::pi / 180.0;
  // The coherent mover occupies a 15-degree sector at a random azimuth inside the field of view.
  const double mover_azimuth = rng.uniform(-spec.max_azimuth_deg, spec.max_azimuth_deg) * deg;
  for (uint32_t i = 0; i < n; ++i) {
    // Outliers are spread over the scan's indices so no estimator can exploit their order.
    const bool inlier = (static_cast<uint64_t>(i) * n_outliers) / n ==
                        (static_cast<uint64_t>(i + 1) * n_outliers) / n;
    double azimuth = rng.uniform(-spec.max_azimuth_deg, spec.max_azimuth_deg) * deg;
    if (!inlier && spec.outlier_model == OutlierModel::coherent_mover) {
      azimuth = mover_azimuth + rng.uniform(-7.5, 7.5) * deg;
    }
    const double elevation =
        spec.dimensions == 3 ? rng.uniform(-spec.max_elevation_deg, spec.max_elevation_deg) * deg
                             : 0.0;
    const double range = rng.uniform(spec.min_range, spec.max_range);
    const Eigen::Vector3d r(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    double doppler = -r.dot(out.velocity) + spec.doppler_noise * rng.normal();
    if (!inlier) {
      if (spec.outlier_model == OutlierModel::random_doppler) {
        doppler = rng.uniform(-spec.max_outlier_doppler, spec.max_outlier_doppler);
      } else {
        Eigen::Vector3d mover = spec.mover_velocity;
        if (spec.dimensions == 2) mover.z() = 0.0;
        doppler = -r.dot(out.velocity - mover) + spec.doppler_noise * rng.normal();
      }
    }
    s.x.push_back(range * r.x());
    s.y.push_back(range * r.y());
    s.z.push_back(range * r.z());
    s.doppler.push_back(doppler);
    if (spec.with_snr) s.snr.push_back(rng.uniform(5.0, 35.0));
    s.label.push_back(inlier ? 1 : 0);
    out.is_inlier.push_back(inlier ? 1 : 0);
  }
  return out;
}

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// The origin of every detection, in a random order so that no estimator can exploit it.
std::vector<Origin> draw_origins(const SceneSpec& spec, sdk::SplitMix64& rng) {
  const uint32_t n = spec.detections;
  std::vector<Origin> origins;
  origins.reserve(n);
  const auto count = [n](double share) { return static_cast<uint32_t>(std::lround(share * n)); };
  for (std::size_t k = 0; k < spec.movers.size(); ++k) {
    origins.insert(origins.end(), count(spec.movers[k].share), static_cast<Origin>(k + 1));
  }
  origins.insert(origins.end(), count(spec.ghost_fraction), Origin::ghost);
  if (origins.size() > n) origins.resize(n);
  origins.resize(n, Origin::static_scene);
  for (uint32_t i = n; i > 1; --i) std::swap(origins[i - 1], origins[rng.below(i)]);
  return origins;
}

Eigen::Vector3d direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
          std::sin(elevation)};
}

}  // namespace

SceneScan make_scene_scan(const SceneSpec& spec) {
  sdk::SplitMix64 rng(spec.seed);
  SceneScan out;
  out.origin = draw_origins(spec, rng);
  LabeledScan& labeled = out.labeled;
  labeled.velocity = spec.velocity;
  const bool planar = spec.dimensions == 2;
  if (planar) labeled.velocity.z() = 0.0;
  Scan& s = labeled.scan;
  s.reserve(spec.detections);
  for (const Origin origin : out.origin) {
    const int mover = static_cast<int>(origin) - 1;
    double azimuth = rng.uniform(-spec.max_azimuth_deg, spec.max_azimuth_deg) * kDegree;
    if (mover >= 0) {
      const Mover& m = spec.movers[static_cast<std::size_t>(mover)];
      azimuth = (m.azimuth_deg + rng.uniform(-0.5, 0.5) * m.width_deg) * kDegree;
    }
    const double elevation =
        planar ? 0.0 : rng.uniform(-spec.max_elevation_deg, spec.max_elevation_deg) * kDegree;
    const double range = rng.uniform(spec.min_range, spec.max_range);
    // The Doppler follows the true direction; the position reports a perturbed one.
    Eigen::Vector3d relative = labeled.velocity;
    if (mover >= 0) relative -= spec.movers[static_cast<std::size_t>(mover)].velocity;
    if (planar) relative.z() = 0.0;
    double doppler =
        -direction(azimuth, elevation).dot(relative) + spec.doppler_noise * rng.normal();
    if (origin == Origin::ghost)
      doppler = rng.uniform(-spec.max_ghost_doppler, spec.max_ghost_doppler);
    const double azimuth_error = spec.azimuth_noise_deg * kDegree * rng.normal();
    const double elevation_error = planar ? 0.0 : spec.elevation_noise_deg * kDegree * rng.normal();
    const Eigen::Vector3d reported =
        range * direction(azimuth + azimuth_error, elevation + elevation_error);
    s.x.push_back(reported.x());
    s.y.push_back(reported.y());
    s.z.push_back(planar ? 0.0 : reported.z());
    s.doppler.push_back(doppler);
    if (spec.with_snr) {
      const double mean = origin == Origin::static_scene ? spec.static_snr_db
                          : origin == Origin::ghost      ? spec.ghost_snr_db
                                                         : spec.mover_snr_db;
      s.snr.push_back(std::clamp(mean + spec.snr_spread_db * rng.normal(), 0.0, 60.0));
    }
    const uint8_t is_static = origin == Origin::static_scene ? 1 : 0;
    s.label.push_back(static_cast<int8_t>(is_static));
    labeled.is_inlier.push_back(is_static);
    out.azimuth_error.push_back(azimuth_error);
    out.elevation_error.push_back(elevation_error);
  }
  return out;
}

}  // namespace rave::synthetic
