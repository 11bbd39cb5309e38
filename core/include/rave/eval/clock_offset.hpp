// rave/eval/clock_offset.hpp - the clock offset between estimates and their truth.
//
// The offset d is the shift that best lines the estimates up with the truth: the estimate stamped
// t is compared with the truth at t + d, and d minimises the mean square of the error over the
// same rows at every shift (the rows whose truth exists at every d of the search). The search
// runs over |d| <= kClockOffsetRange in kClockOffsetStep steps and is refined by the parabola
// through the best step and its two neighbours; NaN with fewer than kClockOffsetMinRows rows or
// with the minimum at the end of the range. Velocity changes make d observable; at a constant
// velocity the minimum is shallow, which the RMSE at d against the RMSE as stamped shows.
//
// A negative d: the estimates are stamped late (a radar that stamps its scans when they leave
// its processing; a rig's time_offset, rave/rig.hpp). A positive d: the truth is stamped late
// against the estimates. Recorded data has both (docs/vehicle-motion.md: RadarScenes' radars
// stamp 0.1 s late, nuScenes' speed column lags its radars by 0.1-0.15 s).
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include "rave/eval.hpp"

namespace rave {

inline constexpr double kClockOffsetRange = 0.3;   // [s]
inline constexpr double kClockOffsetStep = 0.005;  // [s]
inline constexpr std::size_t kClockOffsetMinRows = 20;

struct ClockOffset {
  double offset = NAN;           // d [s]
  double rmse = NAN;             // the error's RMSE with the truth taken at stamp + d
  double rmse_as_stamped = NAN;  // the same rows' RMSE at d = 0
  std::size_t rows = 0;          // the rows scored at every shift
};

// The search itself: `mean_square(d)` is the mean squared error of `rows` rows with the truth at
// stamp + d, for every d of the search.
ClockOffset minimise_over_shifts(std::size_t rows,
                                 const std::function<double(double)>& mean_square);

// One radar's emitted estimates against its velocity truth (rave eval --estimates --truth): the
// error is the velocity error vector on the observable axes (vz when any row is 3-D: the rule of
// evaluate() and scan_error_norms()).
ClockOffset estimate_clock_offset(std::span<const EstimateForEval> estimates,
                                  std::span<const TruthSample> truth);

// rave eval's line, and its JSON member (", \"clock_offset\": {...}"; see append_json_members).
std::string format_clock_offset_table(const ClockOffset& clock);
std::string clock_offset_json_members(const ClockOffset& clock);

}  // namespace rave
