// rave/io/nuscenes.hpp - nuScenes radar (Caesar et al., CVPR 2020) read as distributed.
//
// DATAROOT holds a version folder (v1.0-mini, v1.0-trainval, ...) with the JSON tables scene,
// sample, sample_data, calibrated_sensor, sensor and ego_pose, the sweeps under samples/ and
// sweeps/ (PCD v0.7 binary: x y z dyn_prop id rcs vx vy vx_comp vy_comp ...), and optionally the
// CAN bus expansion DATAROOT/can_bus/<scene>_pose.json (50 Hz: utime, pos, orientation, vel,
// rotation_rate) and <scene>_ms_imu.json (100 Hz: utime, rotation_rate, linear_accel).
//
// As rave reads it (docs/formats.md):
//   - a scan per RADAR_* sample_data of the scene's samples, in time order; stamps are seconds
//     since the scene's first sample; points in the radar frame (z = 0: the ARS408 is 2-D);
//   - doppler: nuScenes stores no range rate. Its vx, vy are the detection's velocity relative to
//     the radar in the radar frame, so the range rate is their projection on the line of sight,
//     doppler = (x vx + y vy) / sqrt(x^2 + y^2) (positive when receding; docs/formats.md);
//   - label 1 when dyn_prop is stationary (1), stationary candidate (3) or crossing stationary
//     (5), else 0;
//   - the vehicle: the CAN bus pose (x, y, yaw, v = vel[0], yaw_rate = rotation_rate[2]) when
//     present, else the scene's ego poses with v and yaw rate by central differences; truth per
//     scan = radar_velocity_on_vehicle() of the mounting (calibrated_sensor) at the vehicle's (v,
//     yaw_rate) interpolated linearly at the scan's stamp;
//   - a sweep with no points has a truth row and no scan.
// Source specs: `nuscenes:DATAROOT:SCENE:CHANNEL` (CHANNEL = RADAR_FRONT ... or the short names
// front, left, right, rear_left, rear_right) and `nuscenes:DATAROOT:SCENE` (the rig).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rave/io/pcd.hpp"
#include "rave/io/rig.hpp"
#include "rave/io/scan_source.hpp"

namespace rave::io {

inline constexpr std::string_view kNuScenesPrefix = "nuscenes:";

struct NuScenesSpec {
  std::filesystem::path dataroot;
  std::string scene;
  std::string channel;  // the short radar name (front, ...); empty for the rig
};

bool is_nuscenes_spec(std::string_view spec);
NuScenesSpec parse_nuscenes_spec(std::string_view spec);

// RADAR_FRONT -> front, RADAR_FRONT_LEFT -> left, RADAR_FRONT_RIGHT -> right,
// RADAR_BACK_LEFT -> rear_left, RADAR_BACK_RIGHT -> rear_right (the shared data's folder names);
// a short name is returned as it is; InputError for anything else.
std::string nuscenes_radar_name(std::string_view channel);

// One sweep's scan (stamp left 0) from a parsed PCD; InputError naming `file` and the field of a
// missing or non-finite value.
Scan nuscenes_scan(const PcdCloud& cloud, const std::string& file);

// The version folders (holding scene.json) of a data root, sorted; InputError when none.
std::vector<std::filesystem::path> nuscenes_versions(const std::filesystem::path& dataroot);
// Every scene name of the data root, in the tables' order (version by version).
std::vector<std::string> nuscenes_scene_names(const std::filesystem::path& dataroot);

RigRecording read_nuscenes_scene(const std::filesystem::path& dataroot, const std::string& scene);
std::unique_ptr<ScanSource> open_nuscenes(std::string_view spec, const SourceOptions& options);

}  // namespace rave::io
