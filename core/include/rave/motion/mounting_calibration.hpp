// rave/motion/mounting_calibration.hpp - each radar's mounting yaw error, from the rig's own
// estimates and no ground truth.
//
// A car does not slip sideways at its rear axle, the car frame's origin for RadarScenes and
// nuScenes: at yaw rate w and forward speed u, a radar mounted at (x, y) moves in the car frame
// with (u - w y, w x). The radar's own estimate v_r, turned into the car frame with the
// configured yaw, points that way only when the yaw is right; a mounting yaw that is off by eps
// turns it by -eps. Per scan faster than `min_speed`, with w from the body motion at its stamp
// (|w| <= max_yaw_rate, where the w x t term stays a small part of the direction), u follows
// from the speed the radar sees, |v_r|^2 = (u - w y)^2 + (w x)^2, and the scan's eps is the angle
// from the measured direction to the predicted one. A radar's error is the median over its
// scans: the few a mover captured do not move it.
//
// The no-slip condition cannot tell the radars' common yaw error from the car's own track angle
// delta (the direction its rear axle travels in the rig's frame: the wheels' thrust angle, and how
// the data set defined its car frame). The no-slip errors are e_r = eps_r - delta, with eps_r the
// mounting errors. Two priors share the common part out: eps_r ~ N(0, s^2) independently (the
// data set's calibration, its s estimated from the scatter of the e_r about their mean e), and
// delta ~ N(0, track_angle_sigma^2). The posterior mean is
//
//     delta = -e (sigma_t^2 / (sigma_t^2 + s^2 / n)),   eps_r = e_r + delta   (n radars)
//
// so a rig whose radars agree with each other keeps its configured common yaw (the car's own
// frame), and one whose radars disagree is corrected towards no slip. The relative errors
// e_r - e are corrected in full either way: they do not depend on delta.
//
// Why: the data sets' mountings are off by up to 1.4 degrees (docs/vehicle-motion.md), and one
// robust problem over all radars turns such errors into a lateral velocity of the body that dead
// reckoning integrates into a sideways drift of about 1 % of the distance.
#pragma once

#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include "rave/motion/body_csv.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

struct MountingYawOptions {
  double min_speed = 2.0;      // [m/s] slower scans say little about a direction
  double max_yaw_rate = 0.2;   // [rad/s] the body's w at the scan's stamp
  std::size_t min_scans = 20;  // fewer usable scans leave the radar's yaw as configured
  // [s] the body estimate whose yaw rate a scan takes is the nearest usable one, at most this far
  // from the scan's stamp (the body steps are the scans' own stamps for every fusion)
  double max_stamp_gap = 0.05;
  // [rad] prior standard deviation of the car's track angle (above). A wheel alignment keeps a
  // car's thrust angle within a few tenths of a degree. 0: the no-slip condition is exact and
  // every radar takes its whole no-slip error; infinity: the rig keeps its configured common yaw.
  double track_angle_sigma = 0.25 * std::numbers::pi / 180.0;
};

// Throws std::invalid_argument naming the bad field.
void validate(const MountingYawOptions& options);

struct MountingYawError {
  std::string radar;
  double yaw_error = 0.0;      // [rad] true yaw - configured yaw; 0 when not estimated
  double no_slip_error = 0.0;  // [rad] the median of the scans' errors: yaw_error + track angle
  std::size_t scans = 0;       // scans it rests on
  double spread = 0.0;         // [rad] median absolute deviation of the scans' errors
  bool estimated = false;      // false: too few usable scans, or not a planar mounting
};

struct MountingYawCalibration {
  std::vector<MountingYawError> radars;  // one per radar of the rig, in its order
  double track_angle = 0.0;              // [rad] delta above; 0 with fewer than two radars
  double mean_no_slip_error = 0.0;       // [rad] e above, over the estimated radars
  double mean_error_sigma = 0.0;         // [rad] s / sqrt(n): how well the radars agree
  std::size_t estimated = 0;             // n
};

// What was found, as rave estimate and the odometry experiment report it: "mounting yaw +0.534
// deg (no slip +0.600 deg, spread 0.210 deg, 180 scans)" or "mounting yaw not estimated (12
// usable scans)"; for the rig "track angle -0.437 deg (mean no-slip error +0.475 +- 0.074 deg
// over 5 radars)", or "track angle not estimated (...)" with fewer than two estimated radars.
std::string describe(const MountingYawError& error);
std::string describe(const MountingYawCalibration& calibration);

// estimates[r] are radar r's pipeline estimates (estimate_radars), `body` the body motion they
// give (any fusion; only its yaw rate is used). With a single estimated radar the scatter s is
// unknown: it takes its whole no-slip error, as with track_angle_sigma = 0.
MountingYawCalibration estimate_mounting_yaw(
    const Rig& rig, const std::vector<std::vector<ScanEstimate>>& estimates,
    const std::vector<BodyEstimate>& body, const MountingYawOptions& options = {});

// `rig` with every estimated error added to its radar's yaw (rotation recomputed).
Rig corrected_rig(const Rig& rig, const MountingYawCalibration& calibration);

}  // namespace rave::motion
