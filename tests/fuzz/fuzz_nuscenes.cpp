// Fuzzes the nuScenes reader: the first byte picks what the rest of the input is, either a radar
// PCD sweep (parse_pcd + nuscenes_scan) or one JSON table of a small valid data root (scene,
// sample, sample_data, sensor, calibrated_sensor, ego_pose, or the CAN bus pose) read as a scene.
// Anything wrong must end in rave::InputError, never a crash or another exception.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../harness/file_bytes.hpp"
#include "../io/dataset_files.hpp"
#include "rave/error.hpp"
#include "rave/io/nuscenes.hpp"

namespace {

namespace fs = std::filesystem;

// A small valid scene (two radars, four sweeps each, a CAN bus pose), written once per process.
const fs::path& dataroot() {
  static const fs::path root = [] {
    const fs::path dir =
        fs::temp_directory_path() / ("rave_fuzz_nuscenes_" + std::to_string(getpid()));
    rave::test::NuScenesFiles f;
    f.first_sample_timestamp = 1'000'000;
    f.mountings = {
        {"RADAR_FRONT", rave::make_mount("front", Eigen::Vector3d(3.4, 0.0, 0.5), 0.0)},
        {"RADAR_BACK_LEFT", rave::make_mount("rear_left", Eigen::Vector3d(-0.5, 0.6, 0.5), 3.0)}};
    for (int k = 0; k < 8; ++k) {
      rave::test::NsSweep s;
      s.channel = k % 2 ? "RADAR_FRONT" : "RADAR_BACK_LEFT";
      s.timestamp = 1'000'000 + 40'000 * k;
      s.ego_x = 0.3 * k;
      s.points = {{10.0, 1.0, -5.0, -0.5, 2.0, 1}, {20.0, -4.0, -4.0, 0.8, 1.0, 0}};
      f.sweeps.push_back(s);
    }
    for (int k = 0; k < 20; ++k)
      f.can_pose.push_back({1'000'000 + 20'000 * k, 0.1 * k, 0.0, 0.0, 5.0, 0.01});
    rave::test::write_nuscenes(f, dir);
    return dir;
  }();
  return root;
}

const char* const kTables[] = {"v1.0-mini/scene.json",
                               "v1.0-mini/sample.json",
                               "v1.0-mini/sample_data.json",
                               "v1.0-mini/sensor.json",
                               "v1.0-mini/calibrated_sensor.json",
                               "v1.0-mini/ego_pose.json",
                               "can_bus/scene-0001_pose.json"};

void read_table(unsigned which, const std::string& text) {
  const fs::path file = dataroot() / kTables[which % 7];
  const std::string original = rave::test::read_bytes(file);
  rave::test::write_file(file, text);
  try {
    const rave::io::RigRecording rig = rave::io::read_nuscenes_scene(dataroot(), "scene-0001");
    for (const auto& radar : rig.radars) {
      if (radar.scans.size() > radar.truth.size()) __builtin_trap();
    }
  } catch (const rave::InputError&) {
  }
  rave::test::write_file(file, original);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] < 128) {
    try {
      const rave::io::PcdCloud cloud = rave::io::parse_pcd(rest, "fuzz.pcd");
      for (const auto& column : cloud.columns) {
        if (column.size() != cloud.points) __builtin_trap();
      }
      const rave::Scan scan = rave::io::nuscenes_scan(cloud, "fuzz.pcd");
      if (scan.size() != cloud.points) __builtin_trap();
    } catch (const rave::InputError&) {
    }
  } else {
    read_table(data[0] - 128u, rest);
  }
  return 0;
}
