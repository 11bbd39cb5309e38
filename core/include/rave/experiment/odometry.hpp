// rave/experiment/odometry.hpp - the experiment's odometry table: each pipeline on each rig, its
// vehicle motion dead-reckoned and scored against the vehicle's truth (the RAVE paper's Table 3;
// docs/vehicle-motion.md has the maths and the protocol).
//
// Per [[rig]] (schema.hpp) the radars' scans are read once; then the rows of its table:
//   truth            the truth's own speed and yaw rate integrated: the floor of dead reckoning
//                    scored against the truth's poses
//   fused (F)        per pipeline and [odometry] fusion F: estimate_rig() (rig_estimator.hpp),
//                    the yaw from the fusion's own yaw rate
//   fused (F) + gyro per fusion F but naive, the rig fused again with its gyro in the fusion
//                    (RigEstimateOptions::gyro; rigs with a gyro)
//   ... + the truth's yaw rate   with [odometry] truth_yaw: the same body motion, the yaw from
//                    vehicle.csv's yaw rate (an oracle: what the speed and lateral velocity
//                    alone give)
//   fused (F, mounting yaws calibrated)   with [odometry] calibrate_yaw: each radar's mounting
//                    yaw estimated first (mounting_calibration.hpp), then the rows above again
//   fused (filter, noise identified)   with [odometry] identify_noise: the filter fusion's
//                    rows again with its noise identified from the drive first (fusion.hpp's
//                    identify_filter_noise)
//   fused (F, no heading aid)   with [odometry] unaided: each of those again with the fused yaw
//                    rate as it is (every fused row has the heading aid otherwise,
//                    heading_aid.hpp)
//   <radar> + gyro   each radar alone, its pipeline estimates moved to the car origin through
//                    its mounting with the gyro's yaw rate; "<radar>, no slip" on a rig without
//                    a gyro (vy = 0 at the origin gives the yaw rate); with single_radars only,
//                    for planar mountings; with truth_yaw each also with vehicle.csv's yaw rate
//                    (an oracle: the "best single radar with the true yaw rate")
// Every trajectory is integrated by the Euler rule from the origin (`rave odometry`'s default), so
// a row is what `rave estimate --rig`, `rave odometry` and `rave eval --trajectory` give, up to
// the 6 digits those files keep. Rigs run one after the other, each pipeline once per rig.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rave/eval/trajectory.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/loader.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/trajectory_io.hpp"

namespace rave::experiment {

struct OdometryRun {
  std::string rig;       // RigSpec::name
  std::string pipeline;  // PipelineSpec::name; empty for the truth row
  std::string label;     // the pipeline's label, "truth" for the truth row
  // For file names: floor, fused_<F>[_identified][_calibrated][_unaided][_gyro | _truthyaw]
  // (F: detections, naive, filter), <radar>_gyro, <radar>_noslip.
  std::string variant;
  std::string motion;  // for tables: "fused (detections)", "front + gyro", ...
  bool yaw_from_gyro = false;
  bool no_slip = false;  // a single radar without a gyro: vy = 0 at the car origin assumed
  bool oracle = false;   // the heading from the truth's yaw rate: never in bold
  // The body motion integrated and the trajectory's score. The yaw-rate RMSE is NaN when the yaw
  // came from the gyro (the column would show the gyro's, not the estimator's), the lateral RMSE
  // when vy = 0 was assumed.
  BodyMotionScore body;
  TrajectoryScore trajectory;
  std::vector<SpeedError> speed_errors;  // the body motion's, per usable row (speed_errors())
  // Fused rows, with [odometry] truth_yaw: the speed against the best single radar with the
  // truth's yaw rate (of the same pipeline; the rig's <radar>_truthyaw row of the lowest speed
  // RMSE against the column, and the one against the poses), each with its paired
  // block-bootstrap interval (compare_speed).
  std::string best_single_column, best_single_poses;  // their `motion`
  RmseDifference speed_vs_best_single, pose_speed_vs_best_single;
  std::vector<motion::BodyEstimate> body_motion;  // fused rows only (written as BODY.csv)
  std::vector<motion::Pose2> poses;
  double seconds = 0.0;  // wall time of the estimation (fused: the whole rig; single: its share)
};

struct OdometryResult {
  std::vector<OdometryRun> runs;   // per rig in the file's order: truth, then per pipeline
  std::vector<std::string> notes;  // readers' notes and skipped radars, for stderr
  // Per Experiment::rigs entry, the truth's poses as read (written for the plots).
  std::vector<std::vector<motion::Pose2>> truth_poses;
};

// Runs the table; InputError naming the rig's file for unreadable rigs, truths or gyros.
OdometryResult run_odometry(const Experiment& experiment, const PluginRegistry& registry);

// odometry.csv: one row per run (what tools/plot_experiment.py reads).
std::string odometry_csv(const OdometryResult& result);
// odometry.md: one table per rig, the best estimated value of each error column in bold.
std::string odometry_markdown(const Experiment& experiment, const OdometryResult& result);
// The file name stem of a run under odometry/: "<pipeline>__<rig>__<variant>" (file_name()d;
// the truth row's pipeline is "truth").
std::string odometry_file_stem(const OdometryRun& run);
// odometry.{csv,md} and, under odometry/, each run's trajectory (.tum, from the origin), each
// fused run's body motion (.body.csv) and each rig's truth poses (<rig>__truth_poses.tum, in the
// truth's world frame: for the plots).
void write_odometry(const std::filesystem::path& dir, const Experiment& experiment,
                    const OdometryResult& result);

}  // namespace rave::experiment
