// rave/scan.hpp - one radar scan as the host holds it, and ground truth.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rave/plugin.h"

namespace rave {

// A scan in struct-of-arrays form, so that it can be lent to a plugin without copying.
struct Scan {
  double stamp = 0.0;  // seconds
  std::vector<double> x, y, z, doppler;
  std::vector<double> snr;    // empty when the source has no SNR
  std::vector<int8_t> label;  // data set annotation (1 static, 0 moving), empty when none;
                              // for scoring only, never lent to an estimator

  std::size_t size() const { return doppler.size(); }
  bool has_snr() const { return !snr.empty(); }
  bool has_labels() const { return !label.empty(); }

  void clear() {
    x.clear();
    y.clear();
    z.clear();
    doppler.clear();
    snr.clear();
    label.clear();
  }

  void reserve(std::size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
    doppler.reserve(n);
  }

  // Borrowed view for the plugin ABI; valid while the scan is alive and unchanged.
  rave_detections view() const {
    rave_detections d{};
    d.struct_size = sizeof(rave_detections);
    d.count = static_cast<uint32_t>(size());
    d.x = x.data();
    d.y = y.data();
    d.z = z.data();
    d.doppler = doppler.data();
    d.snr = has_snr() ? snr.data() : nullptr;
    return d;
  }
};

// The radar's velocity in its own frame at one instant.
struct TruthSample {
  double stamp = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

}  // namespace rave
