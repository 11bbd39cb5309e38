// rave/seconds_since.hpp - the one way rave measures a wall-clock span: the seconds of the
// monotonic clock since `start` (summaries, experiment records, the conformance suite's call
// timing).
#pragma once

#include <chrono>

namespace rave {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace rave
