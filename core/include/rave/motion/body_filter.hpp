// rave/motion/body_filter.hpp - the motion model over time of both multi-radar fusions.
//
// A Kalman filter on the body motion x (BodyAxes: (vx, vy, wz) or (v, w)) with the
// constant-velocity model of ModeSelector (rave/pipeline/mode_selection.hpp; Bar-Shalom, Li,
// Kirubarajan 2001, sec. 6.3): x is a random walk driven by white accelerations, Q = q dt with
// spectral densities acceleration_sigma^2 on the linear and angular_acceleration_sigma^2 on the
// angular axes. Each output step takes linear measurements z = H x + e, e ~ N(0, R): the
// detection fusion gives one per step, the whole of x (H = I: the robust solve of the step's
// problem, with its covariance); the filter fusion one per radar scan at the step's stamp (H =
// the radar's 2x3 velocity Jacobian). A measurement further than the chi-square `gate` from the
// prediction is refused once the state is well determined; after `max_gap` without an accepted
// measurement the filter starts again from nothing. It also serves the prediction (the
// rejector's prior and the rows' propagation rate: the recent slope of the filtered state).
// With `lateral_sigma` > 0 every step also measures vy = 0 (the non-holonomic constraint of a
// car at its rear axle, kinematics.hpp's planar_body_from_radar_nonholonomic).
// finish() runs the Rauch-Tung-Striebel smoother (the run is offline) unless `smooth` is off.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "rave/motion/body_csv.hpp"
#include "rave/motion/rig_model.hpp"

namespace rave::motion {

struct BodyFilterOptions {
  double acceleration_sigma = 0.5;          // [m/s^2/sqrt(Hz)]
  double angular_acceleration_sigma = 0.1;  // [rad/s^2/sqrt(Hz)]
  // chi^2; 0: the 99.9 % quantile for the measurement's rows (2: 13.82, 3: 16.27, 6: 22.46)
  double gate = 0.0;
  double max_gap = 0.5;    // [s]
  double rate_span = 0.2;  // [s]: the rate of change is the slope of the state over this span
  // A car does not slide sideways at its rear axle (the car-frame origin of RadarScenes and
  // nuScenes): each step also measures vy = 0 with this standard deviation [m/s]; 0: off.
  double lateral_sigma = 0.0;
  bool smooth = true;
};

// Throws std::invalid_argument naming the bad field.
void validate(const BodyFilterOptions& options);

struct BodyPrediction {
  Solution state;
  SolutionCovariance covariance;
  bool well_determined = false;  // tight enough to gate against and to serve as a prior
  Solution rate;                 // d state / dt [per s]; zero until there is history
};

class BodyFilter {
 public:
  BodyFilter(BodyAxes axes, const BodyFilterOptions& options = {});

  // The prediction at `stamp` (not before the last step); nullopt before the first accepted
  // measurement or after a gap longer than max_gap.
  std::optional<BodyPrediction> predict(double stamp) const;
  // One output step at `stamp` (>= the last) with a measurement of the whole state (n values,
  // n x n covariance), or without (nullptr: the prediction only): begin_step, measure with
  // H = I, end_step. Returns false when the measurement was refused by the gate; `radars` and
  // `measurements` are reported as given for an accepted one.
  bool step(double stamp, const Solution* measurement, const SolutionCovariance* covariance,
            uint32_t radars = 0, uint32_t measurements = 0);
  // The same step in parts, for any number of measurements of part of the state (or more):
  // begin_step(stamp), measure() for each, end_step(). measure() returns false when the gate
  // refuses z = h x (h: m x n with 1 <= m <= RAVE_MAX_UNKNOWNS, r: m x m; other shapes throw
  // std::invalid_argument, and either call before begin_step std::logic_error); end_step
  // reports `radars` and `measurements` when the step accepted any.
  void begin_step(double stamp);
  bool measure(const Eigen::Ref<const Eigen::MatrixXd>& h,
               const Eigen::Ref<const Eigen::VectorXd>& z,
               const Eigen::Ref<const Eigen::MatrixXd>& r);
  void end_step(uint32_t radars, uint32_t measurements);
  // A gyro's yaw rate at the last step's stamp [rad/s], with its standard deviation: one scalar
  // update of wz, when that step accepted its measurement (as the no-slip update).
  void measure_yaw_rate(double rate, double sigma);
  // Every step as a body estimate (smoothed when options.smooth): ok for an accepted
  // measurement, predicted for a step without, failed before the state is determined.
  std::vector<BodyEstimate> finish() const;
  // The log-likelihood of every measurement so far (the prediction error decomposition,
  // Schweppe 1965): the sum of log N(z - H x_pred; 0, H P H^T + R) over the measurements of a
  // well-determined state (before that the prediction is no reference), each squared distance
  // capped at the measurement's gate, so that a refused measurement counts as one on the gate
  // and an outlier cannot dominate. Maximising it over the noise model identifies that model
  // (fusion.hpp: identify_filter_noise).
  double log_likelihood() const { return log_likelihood_; }
  // How many measurements log_likelihood() counts.
  std::size_t likelihood_measurements() const { return likelihood_measurements_; }

 private:
  struct Step {
    double stamp = 0.0;
    Solution predicted_state, state;
    SolutionCovariance predicted_covariance, covariance;
    bool restarted = false;
    bool accepted = false;
    double since_update = 0.0;
    uint32_t radars = 0, measurements = 0;
  };
  bool well_determined(const SolutionCovariance& covariance) const;
  void measure_no_slip(Step& step) const;
  SolutionCovariance process_noise(double dt) const;
  // The last step's state and covariance carried to `stamp` by the motion model (predict()
  // without its rate, which begin_step does not need); false when the motion is lost (nothing
  // accepted yet, or a gap longer than max_gap).
  bool propagate(double stamp, Solution& state, SolutionCovariance& covariance) const;
  Solution recent_rate() const;
  BodyEstimate to_estimate(const Step& step, const Solution& state,
                           const SolutionCovariance& covariance) const;

  BodyAxes axes_;
  BodyFilterOptions options_;
  std::vector<Step> steps_;
  double last_update_ = 0.0;
  bool has_update_ = false;
  double log_likelihood_ = 0.0;
  std::size_t likelihood_measurements_ = 0;
};

}  // namespace rave::motion
