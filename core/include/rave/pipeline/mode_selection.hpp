// rave/pipeline/mode_selection.hpp - choosing among a scan's candidate modes over time.
//
// A consensus rejector on one scan takes the biggest consensus, and a coherent mover or a
// consensus of ghosts sometimes outvotes the static scene (the "captured" scans of issue 10).
// Given the K best distinct modes of each scan (velocity, covariance, consensus log-likelihood,
// inlier count), ModeSelector chooses the one with the best combined evidence
//
//   consensus log-likelihood + log N(v_mode; v_predicted, P_predicted + R_mode)
//
// under a constant-velocity Kalman filter on the radar's velocity (Bar-Shalom, Li, Kirubarajan,
// "Estimation with Applications to Tracking and Navigation", 2001, sec. 6.3: the discretised
// white-noise-acceleration model, here with the velocity as the state: Q = (a dt)^2 I).
// The acceleration a follows the recent motion: `acceleration_gain` (2) times the RMS of the
// recent accelerations measured from consecutive accepted modes (their measurement noise taken
// out), clipped to [min_acceleration, max_acceleration]; max_acceleration is the fallback until
// `acceleration_window` scans of history exist. A fixed a either lets a mover 1 m/s off the
// prediction through at walking speed or breaks a fast start.
//
// The gate (and the prediction term of the score) may allow for more acceleration than the
// filter's own process noise: with `gate_min_acceleration` g > a it uses
// P + (g^2 - a^2) dt^2 I. A small process noise is what makes the filtered estimate smooth, but
// it is learnt from the past, so when the vehicle starts to accelerate (a jerk the constant-
// velocity model does not have) the lagging prediction refused correct modes (hard_automotive_2d
// at 12.5 m/s: 0.25 m/s ahead of the prediction after 0.3 s of 1-2 m/s^2, with a = 0.42 m/s^2).
// Raising min_acceleration to 0.7-1 instead widened the gate the same way, but also the filter's
// noise: the filtered output on hard_crowd_3d went from 0.94 to 1.03-1.07 x the oracle.
//
// It refuses a scan (the state moves to the prediction, the covariance grows) when no mode lies
// inside the gate (chi-square of the innovation), when the chosen mode has fewer than
// `min_inliers` inliers, or (with `weak_mode_gate` > 0) when the chosen mode is less certain than
// the prediction (a larger covariance trace) and lies outside `weak_mode_gate` x the gate under
// the prediction's covariance alone. The innovation gate cannot catch such a mode: its own
// covariance widens the gate until almost any velocity passes. And its covariance understates
// its error: with a few inliers in a weak geometry (a sparse side radar at speed, where the
// Doppler hardly depends on the velocity along the radar's y), one mover inside the band moves
// the fit along the weak direction without raising a residual. It does not lock onto a wrong track:
// when `relock_scans` consecutive refused scans have best-consensus modes that agree with each
// other, it re-initialises on them. The first scan (and the first after a gap longer than
// `max_gap_s`) initialises on its best consensus mode.
//
// Each update returns the per-scan choice and the filtered estimate after it (causal: it uses
// only this scan and the earlier ones), with its covariance. Not thread-safe: one selector per
// sequence.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rave {

struct Mode {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of the velocity (the z row/column
                                                             // is ignored in 2-D)
  double log_likelihood = 0.0;  // consensus log-likelihood; comparable among one scan's modes
  uint32_t inliers = 0;
};

struct ModeSelectionOptions {
  int dimensions = 3;                  // 2 or 3
  double min_acceleration = 0.3;       // [m/s^2] lower clip of the process acceleration
  double max_acceleration = 5.0;       // upper clip, and the fallback without history
  double acceleration_gain = 2.0;      // process acceleration = gain x RMS of the recent ones
  uint32_t acceleration_window = 10;   // accepted scans in the RMS (>= 2)
  double gate_chi2 = 0.0;              // innovation gate; 0: the 99.9 % chi-square quantile
                                       // for the dimensions (13.82 in 2-D, 16.27 in 3-D)
  uint32_t min_inliers = 12;           // a chosen mode with fewer is refused
  uint32_t relock_scans = 3;           // agreeing refused scans that re-initialise the track
  double max_gap_s = 1.0;              // a longer gap between stamps re-initialises
  double weak_mode_gate = 0.0;         // 0: off; else the refusal of weak modes (see above)
  double gate_min_acceleration = 0.0;  // [m/s^2] 0: off; the gate allows at least this (above)
};

// Throws std::invalid_argument naming the bad field, what was expected and what was found.
void validate(const ModeSelectionOptions& options);

enum class ModeDecision : uint8_t {
  initialised,  // first scan or after a gap: the best consensus mode starts the track
  accepted,     // the mode with the best combined evidence, inside the gate
  relocked,     // `relock_scans` refused scans agreed with each other: the track follows them
  refused_no_consistent_mode,
  refused_few_inliers,
  refused_no_modes,
  refused_weak_mode,
};

const char* decision_name(ModeDecision decision);

struct ModeChoice {
  ModeDecision decision = ModeDecision::refused_no_modes;
  int mode = -1;                 // index into the scan's modes; -1 when refused
  std::string reason;            // why, when refused
  double innovation_chi2 = 0.0;  // of the chosen mode (0 for initialised / relocked)
  // The filter's estimate after this scan (the prediction when refused) and its covariance
  // (in 2-D, the z row and column carry no meaning).
  Eigen::Vector3d filtered_velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d filtered_covariance = Eigen::Matrix3d::Zero();

  bool refused() const { return mode < 0; }
};

struct ModeSelectionStats {
  uint32_t scans = 0;
  uint32_t initialised = 0, accepted = 0, relocked = 0;
  uint32_t refused_no_consistent_mode = 0, refused_few_inliers = 0, refused_no_modes = 0;
  uint32_t refused_weak_mode = 0;
  double process_acceleration = 0.0;  // the last one used [m/s^2]
};

class ModeSelector {
 public:
  explicit ModeSelector(const ModeSelectionOptions& options = {});

  // The scan at `stamp` (strictly after the previous one, else std::invalid_argument) with its
  // candidate modes, in any order.
  ModeChoice update(double stamp, const std::vector<Mode>& modes);

  ModeSelectionStats statistics() const { return stats_; }
  // The velocity the next scan is predicted at (constant velocity: the state), none before the
  // first scan.
  std::optional<Eigen::Vector3d> prediction() const {
    if (!initialised_) return std::nullopt;
    return state_;
  }
  // The process acceleration the next prediction would use.
  double process_acceleration() const;

 private:
  ModeChoice initialise(double stamp, const std::vector<Mode>& modes, ModeDecision decision);
  bool challenge(double stamp, const std::vector<Mode>& modes);
  ModeChoice refuse(double stamp, const std::vector<Mode>& modes, ModeDecision decision,
                    std::string reason);
  void remember_acceleration(const Mode& mode, double dt);
  std::optional<std::string> weak_mode(const Mode& mode) const;
  double chi2(const Eigen::Vector3d& innovation, const Eigen::Matrix3d& covariance) const;
  int dims() const { return options_.dimensions; }

  ModeSelectionOptions options_;
  double gate_ = 0.0;
  bool initialised_ = false;
  double stamp_ = 0.0;
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
  // The last accepted mode, for the measured accelerations.
  bool has_last_mode_ = false;
  Mode last_mode_;
  std::vector<double> acceleration_sq_;  // recent squared accelerations per axis, oldest first
  // The challengers: best-consensus modes of consecutive refused scans that agree.
  uint32_t challengers_ = 0;
  Mode last_challenger_;
  double last_challenger_stamp_ = 0.0;
  ModeSelectionStats stats_;
};

}  // namespace rave
