#include "rave/pipeline/zero_velocity.hpp"

#include <algorithm>
#include <cmath>

namespace rave {

bool is_standstill(std::span<const double> doppler, const ZeroVelocityOptions& options,
                   std::optional<double> prior_speed, std::vector<double>& scratch) {
  if (!options.enabled || doppler.empty()) return false;
  if (prior_speed && *prior_speed > options.max_prior_speed) return false;
  scratch.resize(doppler.size());
  std::size_t moving = 0;
  for (std::size_t i = 0; i < doppler.size(); ++i) {
    scratch[i] = std::abs(doppler[i]);
    if (scratch[i] > options.max_median_doppler) ++moving;
  }
  if (static_cast<double>(moving) >
      options.max_moving_fraction * static_cast<double>(doppler.size())) {
    return false;
  }
  // Median of |doppler|: the mean of the two middle values for an even count.
  const std::size_t mid = scratch.size() / 2;
  std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(mid),
                   scratch.end());
  double median = scratch[mid];
  if (scratch.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(scratch.begin(),
                                               scratch.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return median < options.max_median_doppler;
}

}  // namespace rave
