// rave/motion/dead_reckoning.hpp - the vehicle's trajectory from its motion over time.
//
// integrate() starts at the origin (x = y = yaw = 0 at the first usable estimate) and steps from
// one usable estimate k to the next, m (failed steps in between add no pose and are bridged):
//
//   euler (default):  p += R(yaw) (vx, vy)_k dt,             yaw += dyaw,  dyaw = wz_k dt
//   midpoint:         p += R(yaw + dyaw/2) mean_km(vx, vy) dt, yaw += dyaw, dyaw = mean_km(wz) dt
//
// With a gyro, dyaw is the integral of its yaw rate over [t_k, t_m] in both. Euler is the
// protocol of issue 14's reference numbers (it reproduces their truth-integration floor 0.38 /
// 0.82 / 2.61 % over 20 m); midpoint is second order (docs/vehicle-motion.md compares them).
// One pose per usable estimate.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rave/io/estimates_csv.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

enum class Integration { euler, midpoint };

// `gyro` may be empty: the yaw then comes from the estimates' wz.
std::vector<Pose2> integrate(std::span<const BodyEstimate> body,
                             std::span<const GyroSample> gyro = {},
                             Integration rule = Integration::euler);

// The gyro's yaw rate linearly interpolated at `stamp` (held at its ends).
double gyro_rate_at(std::span<const GyroSample> gyro, double stamp);

// How far past its samples a gyro's end value may be held [s]: the few milliseconds by which a
// recorded gyro and the radars start and stop apart (nuScenes: 6-26 ms), not a gyro of another
// drive or clock, whose yaw would otherwise be one held number for the whole run.
inline constexpr double kGyroMaxHold = 1.0;
// Throws InputError naming `gyro_file` unless the samples span [first, last] to within
// kGyroMaxHold at either end (what a gyro is asked to give: the yaw of every usable step).
void check_gyro_span(std::span<const GyroSample> gyro, double first, double last,
                     const std::string& gyro_file);
// The same over the stamps of `body`'s usable steps (none: nothing to check).
void check_gyro_span(std::span<const GyroSample> gyro, std::span<const BodyEstimate> body,
                     const std::string& gyro_file);
// The integral of the (linearly interpolated) gyro over [from, to].
double integrate_gyro(std::span<const GyroSample> gyro, double from, double to);

// A gyro as a measurement of the body's yaw rate in the fusions' filters (rave estimate --rig
// --gyro): every step that accepted a radar measurement also measures wz, the gyro's rate at
// its stamp, with `sigma`. The gyro's bias is not a state: the heading aid that follows takes
// out slow yaw-rate errors, the bias among them (docs/vehicle-motion.md).
struct GyroMeasurement {
  std::span<const GyroSample> samples;  // in time order; empty: no gyro
  double sigma = 0.005;                 // [rad/s]
  // The rate at `stamp`, or nothing when the samples do not span it.
  std::optional<double> rate_at(double stamp) const;
};

// A single radar's per-scan estimates (its own frame) as body motion: with a gyro, wz from it and
// v = R v_r - w x t; without, assuming no sideways slip at the car origin (vy = 0,
// kinematics.hpp). Rows that are not emitted (rejected, failed) stay failed.
std::vector<BodyEstimate> body_from_radar_estimates(const RadarMount& mount,
                                                    std::span<const io::EstimateRow> rows,
                                                    std::span<const GyroSample> gyro = {});

// The truth's own speed and yaw rate as body motion (vy = 0): integrating it is the floor of
// any dead reckoning scored against the truth's poses.
std::vector<BodyEstimate> body_from_vehicle(std::span<const VehicleSample> vehicle);

}  // namespace rave::motion
