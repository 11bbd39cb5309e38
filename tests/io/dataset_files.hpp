// Writers of small RadarScenes and nuScenes files in the data sets' own layouts, for the reader
// tests (HDF5 through the HDF5 C library, JSON and PCD by hand), with ways to damage them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rave/io/rig.hpp"
#include "tests/harness/file_bytes.hpp"  // fresh_folder

namespace rave::test {

namespace fs = std::filesystem;

void write_file(const fs::path& file, const std::string& text);

// ---- RadarScenes --------------------------------------------------------------------------
struct RsDetection {
  int64_t timestamp = 0;
  int sensor = 1;
  double range = 0.0, azimuth = 0.0, rcs = 0.0, vr = 0.0;
  int label_id = 11;
};
struct RsOdometry {
  int64_t timestamp = 0;
  double x = 0.0, y = 0.0, yaw = 0.0, vx = 0.0, yaw_rate = 0.0;
};
struct RsScene {
  int64_t timestamp = 0;
  int sensor = 1;
  std::size_t begin = 0, end = 0;
};
struct RsSensor {
  int id = 1;
  double x = 0.0, y = 0.0, yaw = 0.0;
};
struct RadarScenesFiles {
  std::string sequence_name = "sequence_1";
  int64_t first_timestamp = 0;
  std::vector<RsDetection> detections;  // scene by scene, in time order
  std::vector<RsOdometry> odometry;
  std::vector<RsScene> scenes;
  std::vector<RsSensor> sensors;
  bool float32 = true;        // the distribution's float members; false: float64
  std::string omit_table;     // "radar_data" or "odometry": leave that table out
  std::string string_member;  // write this radar_data member as a string
};
// Appends a scene (its detections at `timestamp`) to `files`.
void add_scene(RadarScenesFiles& files, int64_t timestamp, int sensor,
               const std::vector<RsDetection>& detections);
// sequence_dir/{radar_data.h5, scenes.json} and sequence_dir/../sensors.json.
void write_radarscenes(const RadarScenesFiles& files, const fs::path& sequence_dir);

// ---- nuScenes -----------------------------------------------------------------------------
struct NsPoint {
  double x = 0.0, y = 0.0, vx = 0.0, vy = 0.0, rcs = 0.0;
  int dyn_prop = 1;
};
struct NsSweep {
  std::string channel = "RADAR_FRONT";
  int64_t timestamp = 0;
  std::vector<NsPoint> points;
  double ego_x = 0.0, ego_y = 0.0, ego_yaw = 0.0;  // the ego pose at the sweep
};
struct NsCanPose {
  int64_t utime = 0;
  double x = 0.0, y = 0.0, yaw = 0.0, v = 0.0, yaw_rate = 0.0;
};
struct NsImu {
  int64_t utime = 0;
  double gyro_z = 0.0, ax = 0.0, ay = 0.0;
};
struct NuScenesFiles {
  std::string scene = "scene-0001";
  int64_t first_sample_timestamp = 0;
  std::vector<NsSweep> sweeps;
  std::vector<std::pair<std::string, RadarMount>> mountings;  // channel -> mounting
  std::vector<NsCanPose> can_pose;                            // empty: no CAN bus expansion
  std::vector<NsImu> imu;
  bool float64_pcd = false;  // the data set's PCDs are float32
};
// dataroot/v1.0-mini/*.json, dataroot/sweeps/<channel>/*.pcd, dataroot/can_bus/*.json.
void write_nuscenes(const NuScenesFiles& files, const fs::path& dataroot);
// A nuScenes radar PCD (binary, the data set's fields).
std::string pcd_bytes(const std::vector<NsPoint>& points, bool float64);

}  // namespace rave::test

namespace rave::test {

// A rig in the canonical layout (radars.toml, its folders, vehicle.csv), read back: the radars
// with scans (an excerpt's truth-only radars are left out), their folders as load_rig resolves
// them.
struct CanonicalRig {
  io::RigRecording rig;  // scans from scans.csv, truth from truth.csv, vehicle from vehicle.csv
};
CanonicalRig read_canonical_rig(const fs::path& radars_toml);

// The data sets' own files holding a canonical rig: the same scans (every truth stamp a scene or
// sweep, empty ones too), the vehicle as RadarScenes odometry or as the nuScenes CAN bus pose,
// stamps as integer microseconds after `start`. Positions are stored as range/azimuth
// (RadarScenes) or x, y with vx, vy = doppler * (x, y) / r (nuScenes).
RadarScenesFiles radarscenes_from(const io::RigRecording& rig, int64_t start, bool float32);
NuScenesFiles nuscenes_from(const io::RigRecording& rig, int64_t start, bool float64_pcd);

}  // namespace rave::test
