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
// Why: the data sets' mountings are off by up to 1.4 degrees (docs/vehicle-motion.md), and one
// robust problem over all radars turns such errors into a lateral velocity of the body that dead
// reckoning integrates into a sideways drift of about 1 % of the distance.
#pragma once

#include <cstddef>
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
};

struct MountingYawError {
  std::string radar;
  double yaw_error = 0.0;  // [rad] true yaw - configured yaw; 0 when not estimated
  std::size_t scans = 0;   // scans it rests on
  double spread = 0.0;     // [rad] median absolute deviation of the scans' errors
  bool estimated = false;  // false: too few usable scans, or not a planar mounting
};

// What was found, as rave estimate and the odometry experiment report it: "mounting yaw +0.534
// deg (spread 0.210 deg, 180 scans)" or "mounting yaw not estimated (12 usable scans)".
std::string describe(const MountingYawError& error);

// One entry per radar of `rig`, in its order. estimates[r] are radar r's pipeline estimates
// (estimate_radars), `body` the body motion they give (any fusion; only its yaw rate is used).
std::vector<MountingYawError> estimate_mounting_yaw(
    const Rig& rig, const std::vector<std::vector<ScanEstimate>>& estimates,
    const std::vector<BodyEstimate>& body, const MountingYawOptions& options = {});

// `rig` with every estimated error added to its radar's yaw (rotation recomputed).
Rig corrected_rig(const Rig& rig, const std::vector<MountingYawError>& errors);

}  // namespace rave::motion
