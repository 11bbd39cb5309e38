// rave/rig.hpp - the radars mounted on one vehicle and their `radars.toml`.
//
// The one rig type: the data set readers (rave/io/radarscenes.hpp, nuscenes.hpp) give each
// radar's mounting as a RadarMount, `rave convert` writes a rig with format_rig_toml(), and
// `rave estimate --rig`, `rave odometry`, the fusion and the kinematics read it with load_rig().
//
// The format: one `[[radar]]` table per radar,
//
//   [[radar]]
//   name = "front"        # unique, used by --radar and in messages
//   folder = "front"      # the radar's sequence (any path rave reads), relative to the file
//   x = 3.412             # mounting position of the radar's origin in the car frame [m]
//   y = 0.0               #   (x forward, y left, z up; the origin is the car's reference
//   z = 0.5               #   point, on the rear axle for RadarScenes and nuScenes)
//   yaw = 0.003491        # [rad], rotation about z from the car frame to the radar frame
//   roll = 0.0            # optional [rad], for 3-D rigs; default 0
//   pitch = 0.0           # optional [rad]; default 0
//   time_offset = -0.1    # optional [s], added to the radar's stamps; default 0
//
// time_offset is the radar's clock against the car's (the clock of vehicle.csv, the gyro and
// the other radars): a scan stamped t was measured at t + time_offset. A radar that stamps its
// scans when they leave its processing, not when it measured them, needs a negative one.
// read_rig_scans() applies it to every scan; `rave eval --estimates BODY.csv --truth-vehicle`
// prints the clock offset of an estimate against its truth, which is how to measure it.
//
// The radar-to-car rotation is R = Rz(yaw) Ry(pitch) Rx(roll): a vector u in the radar frame is
// R u in the car frame. Every error names the file, the line, the key, what was expected and
// what was found.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace rave {

struct RadarMount {
  std::string name;
  std::filesystem::path folder;                            // resolved against the rig file's folder
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // t: the radar origin in the car frame
  double roll = 0.0, pitch = 0.0, yaw = 0.0;               // [rad]
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R: radar frame -> car frame
  double time_offset = 0.0;  // [s] radar clock -> car clock: measured at stamp + time_offset

  // True when the radar's boresight plane is the car's ground plane (roll = pitch = 0): a 2-D
  // radar then constrains the planar motion (vx, vy, wz) only.
  bool planar() const { return roll == 0.0 && pitch == 0.0; }
};

// [s] a time_offset beyond +-it is a wrong unit, not a radar's latency: refused.
inline constexpr double kMaxTimeOffset = 10.0;

struct Rig {
  std::filesystem::path file;  // where it was read from
  std::vector<RadarMount> radars;

  // The radar called `name`; throws InputError naming the rig file and the radars it has.
  const RadarMount& radar(const std::string& name) const;
  std::size_t index_of(const std::string& name) const;
};

// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d mount_rotation(double roll, double pitch, double yaw);

// A mounting with its rotation filled in; its folder is its name (the canonical layout).
RadarMount make_mount(std::string name, const Eigen::Vector3d& translation, double yaw,
                      double pitch = 0.0, double roll = 0.0);

// The velocity of a planar-mounted radar (in its own frame) on a car moving forward with `speed`
// and `yaw_rate` without side slip: R(-yaw) (speed - yaw_rate*y, yaw_rate*x, 0), the data sets'
// ground truth. motion::radar_velocity() is the general form; this closed form is what the
// shared data's truth files were written with, to the bit.
Eigen::Vector3d radar_velocity_on_vehicle(const RadarMount& mount, double speed, double yaw_rate);

Rig load_rig(const std::filesystem::path& file);
// The same from text; `name` stands in for the file (messages, relative folders).
Rig parse_rig(const std::string& text, const std::filesystem::path& name);

// The radars.toml of a rig in the canonical layout (each radar's folder named after it), with
// `comment` as its first line. Numbers are the shortest text that reads back to the same double;
// roll and pitch are written only when not 0.
std::string format_rig_toml(const Rig& rig, std::string_view comment);

}  // namespace rave
