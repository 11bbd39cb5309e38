// rave/pipeline/zero_velocity.hpp - stage 2: is the radar standing still?
//
// The RAVE paper (Sec. III-B): a scan is a standstill when the median |doppler| is below
// max_median_doppler and at most max_moving_fraction of the detections exceed it. A robust
// estimator fed such a scan would fit noise, so the pipeline reports v = 0 instead.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "rave/config.hpp"

namespace rave {

// `prior_speed` is the speed of the last accepted estimate, if any; with a finite
// options.max_prior_speed a standstill is not declared while the prior is faster than it.
// `scratch` avoids an allocation per scan.
bool is_standstill(std::span<const double> doppler, const ZeroVelocityOptions& options,
                   std::optional<double> prior_speed, std::vector<double>& scratch);

}  // namespace rave
