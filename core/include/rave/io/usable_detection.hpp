// rave/io/usable_detection.hpp - the one test every scan reader applies to a detection.
//
// An estimator can use a detection when every value it reads is finite and the point is not at
// the radar (x = y = z = 0 has no direction, so no Doppler equation). The readers differ only in
// what they do with a detection that fails it: the CSV reader names the line, the .bin reader
// names the point or drops it (--skip-bad-rows), the bag reader drops it and counts. Header-only
// and C++17, so that the bag reader (a C++17 library of its own) shares it.
#pragma once

#include <cmath>

namespace rave::io {

// x, y, z [m], doppler [m/s] and snr [dB] (0 when the source has none) finite, and the point
// away from the origin.
inline bool usable_detection(double x, double y, double z, double doppler, double snr = 0.0) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(doppler) &&
         std::isfinite(snr) && !(x == 0.0 && y == 0.0 && z == 0.0);
}

}  // namespace rave::io
