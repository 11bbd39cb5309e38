// rave/motion/fusion.hpp - the vehicle's planar motion from its radars' per-scan velocities.
//
// Each radar's pipeline gives one velocity per scan in its own frame, (vx, vy) with a 2x2
// covariance. By kinematics.hpp each is a linear measurement of the body motion x = (vx, vy, wz):
//
//     v_r = J_r x,   J_r = planar_radar_velocity_jacobian(mount_r)   (2x3)
//
// The radars are asynchronous. Output steps are the distinct scan stamps of all radars, in time
// order (output_steps()), so every step has at least one radar scan. Two fusions:
//
// - fuse_naive(): the issue-14 baseline. At each step, every usable estimate within +-window
//   (40 ms) is taken as if it were at the step's time, and (vx, vy, wz) solved by unweighted
//   least squares over their rows. Needs two radars' worth of rank (3); one radar alone fails
//   the step.
// - fuse_filter(): the body filter (body_filter.hpp) with its constant-velocity,
//   constant-yaw-rate motion model (random-walk process noise on vx, vy, wz), each radar
//   estimate an update at its own stamp weighted by its covariance (plus a floor), updates
//   further than `gate` (chi^2, 2 dof) from the prediction refused (a side radar's failure),
//   then a Rauch-Tung-Striebel smoother (the run is offline: the whole sequence is known).
//   Asynchronous radars thus need no common time: the motion model carries the state between
//   their stamps.
// Both are causal in nothing but the filter's forward pass; the smoother uses the future too.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rave/motion/body_csv.hpp"
#include "rave/motion/body_filter.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

// One radar's per-scan velocity estimate as the fusion consumes it.
struct RadarVelocity {
  double stamp = 0.0;
  std::size_t radar = 0;  // index into Rig::radars
  bool usable = false;    // the pipeline emitted it (ok or zero_velocity)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();        // radar frame [m/s]
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // [m^2/s^2]
};

RadarVelocity radar_velocity_from_estimate(const ScanEstimate& estimate, std::size_t radar);

// Every radar's estimates in one list in time order (ties in radar order).
std::vector<RadarVelocity> merge_in_time(const std::vector<std::vector<RadarVelocity>>& per_radar);
// The distinct stamps of a time-ordered list: the output steps.
std::vector<double> output_steps(std::span<const RadarVelocity> merged);

struct NaiveFusionOptions {
  double window = 0.040;  // [s]: estimates within +-window of a step are fused at that step
};

std::vector<BodyEstimate> fuse_naive(const Rig& rig, std::span<const RadarVelocity> merged,
                                     const NaiveFusionOptions& options = {});

struct FilterFusionOptions {
  // The motion model, gate, gap and smoother (body_filter.hpp). Its process noise was chosen on
  // the three recorded rigs (docs/vehicle-motion.md); the gate is chi^2 with 2 dof at 99.97 %
  // (a radar's velocity has two rows).
  BodyFilterOptions motion_model{.gate = 16.0};
  // Each radar estimate's noise is R = covariance_scale^2 C + measurement_floor_sigma^2 I, C its
  // own covariance. The floor [m/s] stands for the model errors that the per-scan covariance of
  // a least-squares fit does not know about (multipath, mounting, timing); the scale for how far
  // that covariance is off.
  double covariance_scale = 1.0;
  double measurement_floor_sigma = 0.1;
};

// `gyro` (when it has samples) also measures wz at every step with an accepted update. Throws
// std::invalid_argument naming a bad option (the scale, the floor, or a field of motion_model).
std::vector<BodyEstimate> fuse_filter(const Rig& rig, std::span<const RadarVelocity> merged,
                                      const FilterFusionOptions& options = {},
                                      const GyroMeasurement& gyro = {});

// The filter fusion's noise model identified from the drive itself, without any truth: the
// four numbers that maximise the likelihood of the radars' estimates under the filter
// (BodyFilter::log_likelihood, the prediction error decomposition), found by the downhill
// simplex over their logarithms. The four are the measurement noise's covariance_scale and
// measurement_floor_sigma and the motion model's acceleration_sigma and
// angular_acceleration_sigma; every other option is taken from `start`, whose four values are
// where the search begins. The identification runs the forward filter only (the smoother does
// not change the likelihood) and without a gyro: a gyro's error is a slowly varying bias, which
// a likelihood of white noise would read as no noise at all.
// A drive whose likelihood counts fewer than kMinNoiseMeasurements radar estimates (about a
// second of a rig) identifies nothing: `start` is kept and `identified` is false.
struct FilterNoiseIdentification {
  FilterFusionOptions options;   // `start` with the four identified values
  bool identified = false;       // enough estimates to identify from
  std::size_t measurements = 0;  // the radar estimates the likelihood counts (at `start`)
  double log_likelihood = 0.0;   // at `options`
  int evaluations = 0;           // filter runs over the drive
  bool converged = false;        // within 2 % on every value before the evaluations ran out
};
inline constexpr std::size_t kMinNoiseMeasurements = 50;

// The search keeps each value within these bounds (a minimum on one stops there).
struct FilterNoiseBounds {
  double min_covariance_scale = 0.01, max_covariance_scale = 100.0;
  double min_floor_sigma = 1e-4, max_floor_sigma = 10.0;                 // [m/s]
  double min_acceleration_sigma = 1e-3, max_acceleration_sigma = 100.0;  // [m/s^2/sqrt(Hz)]
  double min_angular_sigma = 1e-4, max_angular_sigma = 10.0;             // [rad/s^2/sqrt(Hz)]
};

// Throws std::invalid_argument naming a bad option of `start` (as fuse_filter) or a start
// value outside `bounds`.
FilterNoiseIdentification identify_filter_noise(const Rig& rig,
                                                std::span<const RadarVelocity> merged,
                                                const FilterFusionOptions& start = {},
                                                const FilterNoiseBounds& bounds = {});
// "filter noise identified: covariance scale 1.99, floor 0.0051 m/s, ..." for rave estimate.
std::string describe(const FilterNoiseIdentification& noise);

}  // namespace rave::motion
