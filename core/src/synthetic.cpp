#include "rave/synthetic.hpp"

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

}  // namespace rave::synthetic
