// rave/pipeline/gate.hpp - stage 1: keep the detections inside the sensor's trusted volume.
#pragma once

#include <cstdint>
#include <vector>

#include "rave/config.hpp"
#include "rave/scan.hpp"

namespace rave {

// Copies the detections that pass the range, azimuth, elevation and SNR gates into `kept`
// (labels are not copied: estimators never see them) and records for each kept detection its
// index in `scan`. The SNR gate applies only when the scan carries SNR.
void gate_scan(const Scan& scan, const GateOptions& options, Scan& kept,
               std::vector<uint32_t>& kept_index);

}  // namespace rave
