// rave/io/radarscenes.hpp - RadarScenes (Schumann et al., FUSION 2021) read as distributed.
//
// A download holds `data/sensors.json` (mounting of radar_1..radar_4: x, y [m] from the rear axle
// centre, yaw [rad]) and one folder per sequence with `radar_data.h5` and `scenes.json`:
//   - HDF5 dataset `radar_data`, a compound table, one row per detection: timestamp [us],
//     sensor_id, range_sc [m], azimuth_sc [rad] (sensor frame), rcs [dBsm], vr [m/s, range rate],
//     vr_compensated, x_cc, y_cc, x_seq, y_seq, uuid, track_id, label_id (11 = static);
//   - HDF5 dataset `odometry`: timestamp [us], x_seq, y_seq, yaw_seq, vx [m/s], yaw_rate [rad/s];
//   - scenes.json: sequence_name, first_timestamp and `scenes`, one per radar measurement keyed
//     by its timestamp: sensor_id and radar_indices [begin, end) into radar_data.
// Any integer or float member type is accepted (HDF5 converts it); a missing table or member or a
// member of another class (a string) is an InputError naming the file and the member.
//
// As rave reads it: stamps are seconds since scenes.json's first_timestamp; one scan per scene of
// the chosen radar, in the sensor frame (x = range cos(azimuth), y = range sin(azimuth), z = 0),
// doppler = vr, label 1 when label_id is the static class; truth per scene = the radar's velocity
// from the odometry row nearest in time (vx, yaw_rate) and its mounting
// (radar_velocity_on_vehicle()). A scene without detections has a truth row and no scan, as in the
// canonical CSV.
//
// Source specs: `radarscenes:SEQUENCE_DIR:radarN` (one radar, a ScanSource) and
// `radarscenes:SEQUENCE_DIR` (the rig). sensors.json is looked for in SEQUENCE_DIR, then its
// parent.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rave/io/rig.hpp"
#include "rave/io/scan_source.hpp"

namespace rave::io {

inline constexpr std::string_view kRadarScenesPrefix = "radarscenes:";
inline constexpr int kRadarScenesStaticLabel = 11;

struct RadarScenesSpec {
  std::filesystem::path sequence;
  std::string radar;  // "radarN"; empty for the whole rig
};

bool is_radarscenes_spec(std::string_view spec);
RadarScenesSpec parse_radarscenes_spec(std::string_view spec);

// The tables of radar_data.h5, as doubles (timestamps as integers).
struct RadarScenesDetections {
  std::vector<int64_t> timestamp;
  std::vector<double> sensor_id, range, azimuth, rcs, vr, label_id;
};
struct RadarScenesOdometry {
  std::vector<int64_t> timestamp;
  std::vector<double> x, y, yaw, vx, yaw_rate;
};
struct RadarScenesScene {
  int64_t timestamp = 0;
  int sensor_id = 0;
  std::size_t begin = 0, end = 0;  // rows of radar_data
};
struct RadarScenesIndex {
  std::string sequence_name;
  int64_t first_timestamp = 0;
  std::vector<RadarScenesScene> scenes;  // in time order
};
struct RadarScenesSensor {
  int id = 0;
  RadarMount mounting;  // named radarN
};

void read_radarscenes_tables(const std::filesystem::path& h5_file,
                             RadarScenesDetections& detections, RadarScenesOdometry& odometry);
RadarScenesIndex parse_radarscenes_scenes(std::string_view json_text, const std::string& file);
std::vector<RadarScenesSensor> parse_radarscenes_sensors(std::string_view json_text,
                                                         const std::string& file);
// Checks the tables against the index (row ranges, sensor ids, timestamps, finite numbers) and
// builds the rig; `h5_name` names the table file in messages.
RigRecording assemble_radarscenes(const RadarScenesIndex& index,
                                  const RadarScenesDetections& detections,
                                  const RadarScenesOdometry& odometry,
                                  const std::vector<RadarScenesSensor>& sensors,
                                  const std::string& h5_name);

std::filesystem::path find_radarscenes_sensors(const std::filesystem::path& sequence_dir);
RigRecording read_radarscenes_sequence(const std::filesystem::path& sequence_dir);
std::unique_ptr<ScanSource> open_radarscenes(std::string_view spec, const SourceOptions& options);

}  // namespace rave::io
