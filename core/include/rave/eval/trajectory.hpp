// rave/eval/trajectory.hpp - scoring a vehicle's trajectory and body motion against its truth.
//
// The truth is `vehicle.csv` (trajectory_io.hpp): planar poses, forward speed and yaw rate. The
// estimated poses are paired with the truth pose interpolated at their stamps (x, y linearly,
// yaw along the shorter arc); poses outside the truth's time span are not scored.
//
// - ATE: RMSE of the position errors after the rigid SE(2) alignment (rotation + translation,
//   no scale) that minimises it (Horn / Umeyama in closed form).
// - RPE over distance segments (KITTI protocol, the RAVE paper's Table 3): for each start pose
//   i, j = the first pose whose path length from i along the truth reaches L; the error is
//   E = (T_i^-1 T_j)_truth^-1 (T_i^-1 T_j)_estimate; t_rel = mean over i of |trans(E)| / L in %,
//   r_rel = mean over i of |angle(E)| / L in deg/m. Invariant to the estimate's start pose.
// - Drift: the estimate started at the truth's first paired pose; the end-point position error
//   in % of the truth's path length.
// - Body motion: the usable rows (ok, predicted) against the truth interpolated at their stamps:
//   speed |(vx, vy)| vs v (and vs the poses' own speed, pose_speed()), lateral velocity vy vs 0
//   (the car origin does not slide sideways), yaw rate wz vs yaw_rate; coverage = usable rows /
//   rows; and the clock offset of the estimates against the truth (estimate_clock_offset).
#pragma once

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rave/eval/clock_offset.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/planar_transform.hpp"
#include "rave/motion/trajectory_io.hpp"

namespace rave {

inline constexpr double kSegmentLengths[4] = {10.0, 20.0, 50.0, 100.0};

struct SegmentError {
  double length = 0.0;       // L [m]
  std::size_t segments = 0;  // start poses i with a j (0: the trajectory is shorter than L)
  double t_rel = NAN;        // [%]
  double r_rel = NAN;        // [deg/m]
};

struct TrajectoryScore {
  std::size_t poses = 0;      // in the estimate
  std::size_t scored = 0;     // inside the truth's time span
  double truth_length = 0.0;  // path length of the truth over the scored poses [m]
  double ate_rmse = NAN;      // [m]
  double end_error = NAN;     // [m]
  double drift = NAN;         // end_error / truth_length [%]
  std::vector<SegmentError> rpe;
};

// The truth pose at `stamp`, or false outside its time span.
bool interpolate_vehicle_pose(std::span<const motion::VehicleSample> truth, double stamp,
                              motion::Pose2& pose);

// The SE(2) alignment of the positions `from` -> `to` minimising sum |R a + t - b|^2
// (motion::fit_planar_transform on the poses' positions; their yaws do not enter).
motion::PlanarTransform align_se2(std::span<const motion::Pose2> from,
                                  std::span<const motion::Pose2> to);

// Scores `estimate` against paired truth poses (same size, same stamps).
double ate_rmse(std::span<const motion::Pose2> estimate, std::span<const motion::Pose2> truth);
SegmentError relative_pose_error(std::span<const motion::Pose2> estimate,
                                 std::span<const motion::Pose2> truth, double length);

TrajectoryScore score_trajectory(std::span<const motion::Pose2> estimate,
                                 std::span<const motion::VehicleSample> truth,
                                 std::span<const double> lengths = kSegmentLengths);

struct BodyMotionScore {
  std::size_t rows = 0, usable = 0, scored = 0;
  double coverage = 0.0;  // usable / rows
  double speed_rmse = NAN, lateral_rmse = NAN, yaw_rate_rmse = NAN;
  // The speed against the truth's own poses instead of its speed column: the chord of the
  // truth's path over [t - h, t + h] / 2h, h = kPoseSpeedHalfWindow (rows whose window leaves the
  // truth are not in it). On nuscenes_0103 the speed column is 2.2 % below the poses' speed
  // (median over the samples above 2 m/s), and the trajectories are scored against the poses.
  double pose_speed_rmse = NAN;
  std::size_t pose_speed_scored = 0;
  // The speed's scale against each reference, and what is left without it: the estimated speed
  // as (1 + scale) x the reference's by least squares over the same rows as the RMSE, in %, and
  // the RMSE after that scale. A scale error is what dead reckoning turns into drift. It also
  // shows when two motions' speed RMSEs differ by their scale alone: on nuscenes_0103 every
  // radar reads 1.2-1.7 % above the column, which is below the poses, so the radar that reads
  // lowest is nearest the column (docs/vehicle-motion.md).
  double speed_scale = NAN, pose_speed_scale = NAN;                            // [%]
  double speed_rmse_without_scale = NAN, pose_speed_rmse_without_scale = NAN;  // [m/s]
  // The estimates' clock against the truth's (estimate_clock_offset); NaN when not found.
  double clock_offset = NAN;             // [s]
  double clock_offset_speed_rmse = NAN;  // speed vs the poses at stamp + clock_offset [m/s]
};

inline constexpr double kPoseSpeedHalfWindow = 0.25;  // [s]

// The truth's speed at `stamp` from its poses (see BodyMotionScore); NaN outside them.
double pose_speed(std::span<const motion::VehicleSample> truth, double stamp);

// The clock offset of `body` against `truth` (rave/eval/clock_offset.hpp): the error is the speed
// against the truth's poses (pose_speed), over the usable rows whose pose speed exists at every
// shift.
ClockOffset estimate_clock_offset(std::span<const motion::BodyEstimate> body,
                                  std::span<const motion::VehicleSample> truth);

BodyMotionScore score_body_motion(std::span<const motion::BodyEstimate> body,
                                  std::span<const motion::VehicleSample> truth);

// One usable row's speed error |(vx, vy)| - truth against the truth's speed column and against
// its poses (pose_speed), NaN where that truth does not reach: the terms of score_body_motion's
// speed_rmse and pose_speed_rmse.
struct SpeedError {
  double stamp = 0.0;
  double column = NAN, poses = NAN;  // [m/s]
};
std::vector<SpeedError> speed_errors(std::span<const motion::BodyEstimate> body,
                                     std::span<const motion::VehicleSample> truth);

// RMSE(a) - RMSE(b) of two motions' speed errors against one reference (`reference`:
// &SpeedError::column or &SpeedError::poses), with the percentile interval of a paired
// moving-block bootstrap (statistics.hpp): the rows of both on one time line (their stamps
// merged), resampled in blocks of about `block_seconds`, the same resample for both, so that what
// they share (the truth's own errors, the stretch of road) is not counted as a difference. A
// drive tells two motions' speed apart only where the interval excludes 0. A drive shorter than
// kMinSpeedBootstrapBlocks blocks has no interval (NaN).
struct RmseDifference {
  double value = NAN, low = NAN, high = NAN;  // [m/s]
};
inline constexpr double kSpeedBootstrapBlockSeconds = 2.0;
inline constexpr double kSpeedBootstrapConfidence = 0.9;
inline constexpr double kMinSpeedBootstrapBlocks = 5.0;
RmseDifference compare_speed(std::span<const SpeedError> a, std::span<const SpeedError> b,
                             double SpeedError::*reference,
                             double block_seconds = kSpeedBootstrapBlockSeconds,
                             double confidence = kSpeedBootstrapConfidence);

std::string format_trajectory_table(const TrajectoryScore& score);
std::string format_trajectory_json(const TrajectoryScore& score);
std::string format_body_motion_table(const BodyMotionScore& score);
std::string format_body_motion_json(const BodyMotionScore& score);

}  // namespace rave
