// rave/motion/body_csv.hpp - the vehicle's motion over time: the BODY.csv format.
//
// One row per output time step, the motion at the car-frame origin in the car frame:
//
//   stamp,vx,vy,vz,wx,wy,wz,status,radars,measurements,cov_vx_vx,cov_vx_vy,...,cov_wz_wz
//
// - vx, vy, vz [m/s], wx, wy, wz [rad/s]; empty when failed.
// - status: `ok` (estimated from radar data at this step), `predicted` (no usable radar data at
//   this step: the motion model's prediction), `failed` (no estimate at all).
// - radars: how many radars contributed; measurements: how many per-scan inputs (radar scans or
//   radar estimates) were used.
// - cov_a_b: the upper triangle of the 6x6 covariance of (vx, vy, vz, wx, wy, wz), row by row
//   (21 columns). A planar (2-D) estimate has vz = wx = wy = 0 and only the entries among vx, vy,
//   wz filled; every entry involving vz, wx or wy is empty (not observable).
// Written through AtomicFile by the callers: a failed run leaves no file.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rave/motion/kinematics.hpp"

namespace rave::motion {

enum class BodyStatus { ok, predicted, failed };

const char* body_status_name(BodyStatus status);

using BodyCovariance = Eigen::Matrix<double, 6, 6>;

struct BodyEstimate {
  double stamp = 0.0;
  BodyStatus status = BodyStatus::failed;
  bool planar = true;  // (vx, vy, wz) only; vz = wx = wy = 0
  BodyMotion motion;
  BodyCovariance covariance = BodyCovariance::Constant(NAN);
  uint32_t radars = 0;
  uint32_t measurements = 0;

  bool usable() const { return status != BodyStatus::failed; }
};

// Indices of the planar unknowns (vx, vy, wz) in the 6-vector (v, w).
inline constexpr int kPlanarAxes[3] = {0, 1, 5};

// A planar estimate from (vx, vy, wz) and its 3x3 covariance (the other entries NaN).
BodyEstimate planar_body_estimate(double stamp, BodyStatus status, const Eigen::Vector3d& motion,
                                  const Eigen::Matrix3d& covariance);
// The planar (vx, vy, wz) of an estimate.
Eigen::Vector3d planar_motion(const BodyEstimate& e);

std::string body_header();
std::string format_body(const BodyEstimate& e);
// Every error names the file, line and column.
std::vector<BodyEstimate> read_body_csv(const std::filesystem::path& file);
// Writes the header and every row through an AtomicFile.
void write_body_csv(const std::filesystem::path& file, const std::vector<BodyEstimate>& estimates);

}  // namespace rave::motion
