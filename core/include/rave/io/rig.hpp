// rave/io/rig.hpp - a recording of a whole rig: every radar's scans and the vehicle's own motion.
//
// A data set reader (RadarScenes, nuScenes) yields a whole recording as a RigRecording: every
// radar's scans in its own frame with its ground truth, the radar's mounting in the car frame
// (rave/rig.hpp), the car's planar odometry and, when recorded, its IMU. write_rig() stores it in
// the canonical layout of the shared recorded data (one canonical sequence folder per radar,
// `radars.toml`, `vehicle.csv`, `imu.csv`), which a rig reader and `rave estimate --scans
// DIR/<radar>` read back; write_sequence() stores one radar.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rave/io/scan_source.hpp"
#include "rave/rig.hpp"
#include "rave/scan.hpp"

namespace rave::io {

struct VehicleSample {
  double stamp = 0.0;  // s, the scans' clock
  double x = 0.0, y = 0.0, yaw = 0.0;
  double v = 0.0, yaw_rate = 0.0;
};

struct ImuSample {
  double stamp = 0.0;
  double gyro_z = 0.0, ax = 0.0, ay = 0.0;
};

struct RadarRecording {
  RadarMount mounting;             // its folder is its name
  std::vector<Scan> scans;         // scans with at least one detection, in time order
  std::vector<TruthSample> truth;  // one row per recorded scan, empty ones included
};

struct RigRecording {
  std::string name;  // the sequence or scene, for messages
  std::vector<RadarRecording> radars;
  std::vector<VehicleSample> vehicle;
  std::vector<ImuSample> imu;  // empty when the data set has none

  Rig rig() const;  // the radars' mountings
};

// The vehicle's (v, yaw_rate) at `stamp`, linearly interpolated (held at the ends). `vehicle`
// must be non-empty and in time order.
void interpolate_vehicle(const std::vector<VehicleSample>& vehicle, double stamp, double& v,
                         double& yaw_rate);

// The radar called `name` in the rig; InputError listing the rig's radars when there is none.
const RadarRecording& find_radar(const RigRecording& rig, std::string_view name);

// A ScanSource named `spec` over the radar called `radar` of a rig (moved out of it), its truth
// replaced by the file `options.truth` when one is given: a data set reader's one-radar source.
std::unique_ptr<ScanSource> make_rig_radar_source(std::string_view spec, RigRecording rig,
                                                  std::string_view radar,
                                                  const SourceOptions& options);

// Canonical text formats. Numbers are written in the shortest form that reads back to the same
// double (std::to_chars), so converting loses nothing.
std::string format_scans_csv(const std::vector<Scan>& scans);  // stamp,x,y,z,doppler[,snr][,label]
std::string format_vehicle_csv(const std::vector<VehicleSample>& vehicle);
std::string format_imu_csv(const std::vector<ImuSample>& imu);

// `dir`/scans.csv and truth.csv (when there is truth; format_truth_csv, 6 decimals), each
// written atomically.
void write_sequence(const std::vector<Scan>& scans, const std::vector<TruthSample>& truth,
                    const std::filesystem::path& dir);
// `dir`/<radar>/{scans,truth}.csv, radars.toml (format_rig_toml), vehicle.csv and imu.csv (when
// there is an IMU).
void write_rig(const RigRecording& rig, const std::filesystem::path& dir, std::string_view comment);

// True for a source spec that names a whole rig: `radarscenes:SEQUENCE_DIR` or
// `nuscenes:DATAROOT:SCENE` without a radar.
bool is_rig_spec(std::string_view spec);
RigRecording read_rig(std::string_view spec);

}  // namespace rave::io
