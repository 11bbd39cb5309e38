// rave/motion/heading_aid.hpp - the body's yaw rate corrected by the heading changes that its
// static detections show (a second pass over a fused rig, planar rigs only).
//
//   body motion (any fusion) -> poses (dead reckoning, Euler)
//   every key_spacing seconds: the rig's detections within +-cloud_span of the key time that are
//       static under the body motion (|doppler - predicted| <= static_band), in the car frame
//       at the key time -> one cloud per key
//   every pair of keys `interval` apart: register the later cloud onto the earlier
//       (scan_registration.hpp) -> HeadingChange (measured, and what the body motion predicted)
//   one least-squares problem for a yaw-rate correction c(t), piecewise linear between knots
//       knot_spacing apart: sum over the changes of (integral of c over [from, to] - (measured -
//       predicted))^2 / angle_sigma^2, plus a random walk between neighbouring knots
//       (drift_sigma), plus a prior c ~ 0 (correction_sigma) -> every usable step's wz + c(t)
//
// Why: the radars' Doppler gives the yaw rate only through the lever arms of their mountings,
// and a mounting or azimuth error of a few tenths of a degree turns into a yaw-rate error
// proportional to the speed that stays for seconds (docs/vehicle-motion.md: the slow errors of
// every fusion on nuScenes). Registering the positions of static detections measures the heading
// change itself, and a common rotation of a radar turns both of its clouds alike, so mounting
// yaw errors cancel from it (but for objects that one radar sees first and another later).
// Over 1 s the registered change is off by 0.0016-0.0030 rad RMS on the three recorded rigs,
// against 0.006-0.011 rad for the fusions' own yaw rate.
//
// The covariance of a corrected step is the fusion's, unchanged: it reports the fused wz's
// uncertainty, not what the registration added.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rave/motion/body_csv.hpp"
#include "rave/motion/detection_fusion.hpp"  // RigScan
#include "rave/motion/scan_registration.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

struct HeadingAidOptions {
  double key_spacing = 0.5;  // [s] between key times
  double interval = 1.0;    // [s] between the two keys of a change: a whole multiple of key_spacing
  double cloud_span = 0.1;  // [s] scans within +- this of a key time form its cloud
  double static_band = 0.3;  // [m/s] |doppler - the body motion's prediction| of a static point
  // A change further than this from the body motion's prediction is a failed registration [rad]
  // (11 deg in 1 s). Wide, because a fusion that has not settled yet can be 0.1 rad off over
  // its first second (the committed nuScenes excerpt), and then the registration is right.
  double max_angle_error = 0.2;
  // [s] a change is measured only where consecutive usable steps are at most this far apart.
  double max_step_gap = 0.5;
  RegistrationOptions registration;
  double angle_sigma = 0.003;      // [rad] one measured change (measured: the header above)
  double drift_sigma = 0.03;       // [rad/s/sqrt(s)] how fast the correction may change
  double correction_sigma = 0.03;  // [rad/s] the prior on the correction
  // [s] between the knots of the correction: the fused yaw rate's errors last seconds, so a
  // knot every quarter second resolves them with a few unknowns per second of data.
  double knot_spacing = 0.25;
};

// Throws std::invalid_argument naming the bad field.
void validate(const HeadingAidOptions& options);

struct HeadingChange {
  double from = 0.0, to = 0.0;  // key times [s]
  double measured = 0.0;        // [rad] heading(to) - heading(from), registered
  double predicted = 0.0;       // [rad] the same, from the body motion's yaw rate
  std::size_t matches = 0;      // point pairs of the registration
};

// The registered heading changes of a planar rig's body motion. `scans` are the rig's gated
// scans in time order (gate_rig_scans), `body` its fused motion at the output steps.
std::vector<HeadingChange> measure_heading_changes(const Rig& rig, std::span<const RigScan> scans,
                                                   std::span<const BodyEstimate> body,
                                                   const HeadingAidOptions& options = {});

// `body` with every usable step's wz corrected by the changes (the header's least squares);
// unchanged when there are none.
std::vector<BodyEstimate> correct_yaw_rate(std::span<const BodyEstimate> body,
                                           std::span<const HeadingChange> changes,
                                           const HeadingAidOptions& options = {});

// Both: measure_heading_changes, then correct_yaw_rate. `changes` (when given) receives the
// measured changes.
std::vector<BodyEstimate> aid_heading(const Rig& rig, std::span<const RigScan> scans,
                                      std::span<const BodyEstimate> body,
                                      const HeadingAidOptions& options = {},
                                      std::vector<HeadingChange>* changes = nullptr);

}  // namespace rave::motion
