// Fuzzes the RadarScenes reader above the HDF5 library: scenes.json and sensors.json as the fuzzer
// gives them (split at the first NUL byte), checked against small fixed tables and assembled into
// a rig. Anything wrong must end in rave::InputError, never a crash or another exception.
// (radar_data.h5 itself is parsed by libhdf5, which is not fuzzed here.)
#include <cstdint>
#include <cstring>
#include <string>

#include "rave/error.hpp"
#include "rave/io/radarscenes.hpp"

namespace {

// Ten detections of sensors 1 and 2 in scenes at 1000, 2000, ... us; odometry every 500 us.
void fixed_tables(rave::io::RadarScenesDetections& d, rave::io::RadarScenesOdometry& o) {
  for (int i = 0; i < 10; ++i) {
    d.timestamp.push_back(1000 * (1 + i / 5));
    d.sensor_id.push_back(1 + (i / 5) % 2);
    d.range.push_back(i == 7 ? 0.0 : 5.0 + i);  // row 7 is at the origin: refused when used
    d.azimuth.push_back(0.1 * i);
    d.rcs.push_back(1.0);
    d.vr.push_back(-2.0);
    d.label_id.push_back(i % 3 == 0 ? 0 : 11);
  }
  for (int k = 0; k < 8; ++k) {
    o.timestamp.push_back(500 * k);
    for (auto* column : {&o.x, &o.y, &o.yaw, &o.vx, &o.yaw_rate}) column->push_back(0.5 * k);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string scenes = input.substr(0, split);
  const std::string sensors =
      split == std::string::npos
          ? "{\"radar_1\": {\"id\": 1, \"x\": 3.6, \"y\": -0.8, \"yaw\": -1.4}}"
          : input.substr(split + 1);
  static rave::io::RadarScenesDetections detections;
  static rave::io::RadarScenesOdometry odometry;
  if (detections.timestamp.empty()) fixed_tables(detections, odometry);
  try {
    const auto index = rave::io::parse_radarscenes_scenes(scenes, "scenes.json");
    const auto mounting = rave::io::parse_radarscenes_sensors(sensors, "sensors.json");
    const rave::io::RigRecording rig =
        rave::io::assemble_radarscenes(index, detections, odometry, mounting, "radar_data.h5");
    for (const auto& radar : rig.radars) {
      for (const auto& scan : radar.scans) {
        if (scan.x.size() != scan.size() || scan.label.size() != scan.size()) __builtin_trap();
      }
      if (radar.scans.size() > radar.truth.size()) __builtin_trap();  // a scan per scene at most
    }
  } catch (const rave::InputError&) {
  }
  return 0;
}
