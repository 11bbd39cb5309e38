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
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double x = scan.x[i], y = scan.y[i], z = scan.z[i];
    const double horizontal2 = x * x + y * y;
    const double range2 = horizontal2 + z * z;
    if (range2 < min_range2 || range2 > max_range2) continue;
    if (check_azimuth && std::abs(std::atan2(y, x)) > max_azimuth) continue;
    if (check_elevation && std::abs(std::atan2(z, std::sqrt(horizontal2))) > max_elevation) continue;
    if (check_snr && scan.snr[i] < options.min_snr) continue;
    kept.x.push_back(x);
    kept.y.push_back(y);
    kept.z.push_back(z);
    kept.doppler.push_back(scan.doppler[i]);
    if (scan.has_snr()) kept.snr.push_back(scan.snr[i]);
    kept_index.push_back(static_cast<uint32_t>(i));
  }
}

}  // namespace rave
