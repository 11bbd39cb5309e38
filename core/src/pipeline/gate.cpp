#include "rave/pipeline/gate.hpp"

#include <cmath>
#include <numbers>

namespace rave {

void gate_scan(const Scan& scan, const GateOptions& options, Scan& kept,
               std::vector<uint32_t>& kept_index) {
  kept.clear();
  kept_index.clear();
  kept.stamp = scan.stamp;
  const double deg = std::numbers::pi / 180.0;
  const bool check_azimuth = options.max_azimuth_deg < 180.0;
  const bool check_elevation = options.max_elevation_deg < 90.0;
  const bool check_snr = scan.has_snr() && options.min_snr > -kInfinity;
  const double max_azimuth = options.max_azimuth_deg * deg;
  const double max_elevation = options.max_elevation_deg * deg;
  const double min_range2 = options.min_range * options.min_range;
  const double max_range2 = options.max_range * options.max_range;
  // Every detection is written at the end of `kept`, which then advances only past the kept
  // ones: no branch on the (data-dependent) outcome, and no push_back per array.
  const std::size_t n = scan.size();
  const bool has_snr = scan.has_snr();
  const auto resize = [&](std::size_t size) {
    kept.x.resize(size);
    kept.y.resize(size);
    kept.z.resize(size);
    kept.doppler.resize(size);
    if (has_snr) kept.snr.resize(size);
    kept_index.resize(size);
  };
  resize(n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = scan.x[i], y = scan.y[i], z = scan.z[i];
    const double horizontal2 = x * x + y * y;
    const double range2 = horizontal2 + z * z;
    // Written as "not outside" so that a NaN passes on to the stage that reports it.
    bool keep = !(range2 < min_range2 || range2 > max_range2);
    if (check_azimuth) keep = keep && !(std::abs(std::atan2(y, x)) > max_azimuth);
    if (check_elevation) {
      keep = keep && !(std::abs(std::atan2(z, std::sqrt(horizontal2))) > max_elevation);
    }
    if (check_snr) keep = keep && !(scan.snr[i] < options.min_snr);
    kept.x[k] = x;
    kept.y[k] = y;
    kept.z[k] = z;
    kept.doppler[k] = scan.doppler[i];
    if (has_snr) kept.snr[k] = scan.snr[i];
    kept_index[k] = static_cast<uint32_t>(i);
    k += keep ? 1 : 0;
  }
  resize(k);
}

}  // namespace rave
