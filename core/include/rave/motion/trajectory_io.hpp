// rave/motion/trajectory_io.hpp - the files around dead reckoning:
//
// - TUM trajectories (what evo reads): `stamp x y z qx qy qz qw` per line, space-separated, `#`
//   comments; the pose of the car frame in the world. rave writes planar poses (z = 0, the
//   quaternion a rotation about z) and reads any: the yaw is taken from the full quaternion.
// - `vehicle.csv` (`stamp,x,y,yaw,v,yaw_rate`): the car's planar pose in the world, its forward
//   speed and yaw rate (the truth of the multi-radar rigs, /work/shared/data/README.md).
// - `imu.csv` (`stamp,gyro_z[,...]`): a gyro's yaw rate.
// Stamps must increase strictly; every error names the file, line and column.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rave::motion {

struct Pose2 {
  double stamp = 0.0;
  double x = 0.0, y = 0.0;  // [m]
  double yaw = 0.0;         // [rad]
};

struct VehicleSample {
  Pose2 pose;
  double speed = 0.0;     // forward, [m/s]
  double yaw_rate = 0.0;  // [rad/s]
};

struct GyroSample {
  double stamp = 0.0;
  double yaw_rate = 0.0;  // [rad/s]
};

std::string format_tum(const std::vector<Pose2>& poses);
void write_tum(const std::filesystem::path& file, const std::vector<Pose2>& poses);
std::vector<Pose2> read_tum(const std::filesystem::path& file);
// The same from text; `name` stands in for the file in messages.
std::vector<Pose2> parse_tum(const std::string& text, const std::string& name);

std::vector<VehicleSample> read_vehicle_csv(const std::filesystem::path& file);
std::vector<GyroSample> read_gyro_csv(const std::filesystem::path& file);

// Wraps an angle into (-pi, pi].
double wrap_angle(double angle);

// T_from^-1 T_to: where `to` lies in the frame of `from` (the stamp is the time between them,
// the yaw the wrapped heading change).
Pose2 relative_pose(const Pose2& from, const Pose2& to);

}  // namespace rave::motion
