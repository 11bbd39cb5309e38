#include "rave/motion/body_filter.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "axis_update.hpp"
#include "option_checks.hpp"

namespace rave::motion {

namespace {

// Below these standard deviations the state counts as determined (before that, the first
// radars have not yet pinned down every unknown).
constexpr double kDeterminedSpeedSigma = 1.0;    // [m/s]
constexpr double kDeterminedAngularSigma = 0.1;  // [rad/s]
// The state before any measurement: nothing known (std 100 m/s, 10 rad/s).
constexpr double kUnknownSpeedVariance = 1e4, kUnknownAngularVariance = 1e2;

}  // namespace

void validate(const BodyFilterOptions& options) {
  detail::require_positive("body filter", "acceleration_sigma", options.acceleration_sigma);
  detail::require_positive("body filter", "angular_acceleration_sigma",
                           options.angular_acceleration_sigma);
  detail::require_positive("body filter", "max_gap", options.max_gap);
  detail::require_positive("body filter", "rate_span", options.rate_span);
  detail::require_non_negative("body filter", "lateral_sigma", options.lateral_sigma, " (0: off)");
  if (!(options.gate >= 0.0)) {
    throw std::invalid_argument(
        "body filter: gate: expected >= 0 (0: the 99.9 % quantile), found " +
        std::to_string(options.gate));
  }
}

BodyFilter::BodyFilter(BodyAxes axes, const BodyFilterOptions& options)
    : axes_(axes), options_(options) {
  validate(options);
}

namespace {

// The 99.9 % quantile of chi^2 with `rows` (1 to RAVE_MAX_UNKNOWNS = 6) degrees of freedom.
double default_gate(Eigen::Index rows) {
  constexpr double kQuantile[] = {10.83, 13.82, 16.27, 18.47, 20.52, 22.46};
  return kQuantile[rows - 1];
}

}  // namespace

bool BodyFilter::well_determined(const SolutionCovariance& covariance) const {
  for (int k = 0; k < covariance.rows(); ++k) {
    const double limit =
        is_angular_unknown(axes_, k) ? kDeterminedAngularSigma : kDeterminedSpeedSigma;
    if (!(covariance(k, k) < limit * limit)) return false;
  }
  return true;
}

SolutionCovariance BodyFilter::process_noise(double dt) const {
  const int n = unknown_count(axes_);
  SolutionCovariance q = SolutionCovariance::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    const double sigma = is_angular_unknown(axes_, k) ? options_.angular_acceleration_sigma
                                                      : options_.acceleration_sigma;
    q(k, k) = sigma * sigma * dt;
  }
  return q;
}

// The slope of the filtered state over the last rate_span seconds (zero without that history).
Solution BodyFilter::recent_rate() const {
  const int n = unknown_count(axes_);
  if (steps_.empty()) return Solution::Zero(n);
  const Step& last = steps_.back();
  for (std::size_t k = steps_.size() - 1; k-- > 0;) {
    if (steps_[k + 1].restarted) break;
    const double dt = last.stamp - steps_[k].stamp;
    if (dt >= options_.rate_span) return (last.state - steps_[k].state) / dt;
  }
  return Solution::Zero(n);
}

bool BodyFilter::propagate(double stamp, Solution& state, SolutionCovariance& covariance) const {
  if (!has_update_ || stamp - last_update_ > options_.max_gap) return false;
  const Step& last = steps_.back();
  state = last.state;
  covariance = last.covariance + process_noise(stamp - last.stamp);
  return true;
}

std::optional<BodyPrediction> BodyFilter::predict(double stamp) const {
  BodyPrediction p;
  if (!propagate(stamp, p.state, p.covariance)) return std::nullopt;
  p.well_determined = well_determined(p.covariance);
  p.rate = recent_rate();
  return p;
}

bool BodyFilter::step(double stamp, const Solution* measurement,
                      const SolutionCovariance* covariance, uint32_t radars,
                      uint32_t measurements) {
  begin_step(stamp);
  const int n = unknown_count(axes_);
  const bool accepted = measurement == nullptr ||
                        measure(SolutionCovariance::Identity(n, n), *measurement, *covariance);
  end_step(radars, measurements);
  return accepted;
}

void BodyFilter::begin_step(double stamp) {
  const int n = unknown_count(axes_);
  Step s;
  s.stamp = stamp;
  if (!propagate(stamp, s.predicted_state, s.predicted_covariance)) {
    // Lost (or never had) the motion: start again from nothing rather than gate against a
    // stale state.
    s.restarted = true;
    s.predicted_state = Solution::Zero(n);
    s.predicted_covariance = SolutionCovariance::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      s.predicted_covariance(k, k) =
          is_angular_unknown(axes_, k) ? kUnknownAngularVariance : kUnknownSpeedVariance;
    }
  }
  s.state = s.predicted_state;
  s.covariance = s.predicted_covariance;
  steps_.push_back(std::move(s));
}

bool BodyFilter::measure(const Eigen::Ref<const Eigen::MatrixXd>& h,
                         const Eigen::Ref<const Eigen::VectorXd>& z,
                         const Eigen::Ref<const Eigen::MatrixXd>& r) {
  // At most RAVE_MAX_UNKNOWNS rows: no allocation per update.
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, RAVE_MAX_UNKNOWNS,
                             RAVE_MAX_UNKNOWNS>;
  if (steps_.empty()) throw std::logic_error("body filter: measure() before any begin_step()");
  Step& s = steps_.back();
  const Eigen::Index m = h.rows();
  if (m < 1 || m > RAVE_MAX_UNKNOWNS || h.cols() != s.state.size() || z.size() != m ||
      r.rows() != m || r.cols() != m) {
    throw std::invalid_argument(
        "body filter: measure(): expected h of 1 to " + std::to_string(RAVE_MAX_UNKNOWNS) +
        " rows and " + std::to_string(s.state.size()) + " columns, z and r of its rows; found h " +
        std::to_string(m) + "x" + std::to_string(h.cols()) + ", z " + std::to_string(z.size()) +
        ", r " + std::to_string(r.rows()) + "x" + std::to_string(r.cols()));
  }
  const Rows hp = h * s.covariance;
  const Eigen::LDLT<Rows> solver(hp * h.transpose() + r);
  const Solution innovation = z - h * s.state;
  // Gated only once determined: before that the prediction is no reference.
  const double gate = options_.gate > 0.0 ? options_.gate : default_gate(z.size());
  if (well_determined(s.covariance)) {
    const double distance = innovation.dot(solver.solve(innovation));
    log_likelihood_ -= 0.5 * (std::min(distance, gate) + solver.vectorD().array().log().sum() +
                              static_cast<double>(m) * std::log(2.0 * std::numbers::pi));
    ++likelihood_measurements_;
    if (distance > gate) return false;
  }
  // K = P H^T S^-1, and the Joseph form keeps P symmetric positive semi-definite.
  const Rows gain = solver.solve(hp).transpose();
  const SolutionCovariance i_kh =
      SolutionCovariance::Identity(s.covariance.rows(), s.covariance.cols()) - gain * h;
  s.state += gain * innovation;
  s.covariance = i_kh * s.covariance * i_kh.transpose() + gain * r * gain.transpose();
  s.accepted = true;
  last_update_ = s.stamp;
  has_update_ = true;
  return true;
}

void BodyFilter::end_step(uint32_t radars, uint32_t measurements) {
  if (steps_.empty()) throw std::logic_error("body filter: end_step() before any begin_step()");
  Step& s = steps_.back();
  if (s.accepted) {
    s.radars = radars;
    s.measurements = measurements;
    measure_no_slip(s);
  }
  s.since_update = has_update_ ? s.stamp - last_update_ : options_.max_gap + 1.0;
}

// The scalar update with vy = 0, R = lateral_sigma^2 (vy is unknown 1 on both axes).
void BodyFilter::measure_no_slip(Step& step) const {
  if (options_.lateral_sigma <= 0.0) return;
  detail::measure_axis(step.state, step.covariance, 1, 0.0, options_.lateral_sigma);
}

void BodyFilter::measure_yaw_rate(double rate, double sigma) {
  if (steps_.empty() || !steps_.back().accepted) return;
  Step& step = steps_.back();
  const Eigen::Index wz = axes_ == BodyAxes::planar ? 2 : 5;
  detail::measure_axis(step.state, step.covariance, wz, rate, sigma);
}

BodyEstimate BodyFilter::to_estimate(const Step& step, const Solution& state,
                                     const SolutionCovariance& covariance) const {
  BodyStatus status = step.accepted ? BodyStatus::ok : BodyStatus::predicted;
  if (step.since_update > options_.max_gap || !well_determined(covariance)) {
    status = BodyStatus::failed;
  }
  BodyEstimate e;
  if (axes_ == BodyAxes::planar) {
    e = planar_body_estimate(step.stamp, status, state, covariance);
  } else {
    e.stamp = step.stamp;
    e.status = status;
    e.planar = false;
    e.motion.linear = state.head<3>();
    e.motion.angular = state.tail<3>();
    e.covariance = covariance;
  }
  if (status == BodyStatus::failed) {
    e.motion = BodyMotion{};
    e.motion.linear.setConstant(NAN);
    e.motion.angular.setConstant(NAN);
  }
  e.radars = step.radars;
  e.measurements = step.measurements;
  return e;
}

std::vector<BodyEstimate> BodyFilter::finish() const {
  std::vector<Solution> state(steps_.size());
  std::vector<SolutionCovariance> covariance(steps_.size());
  for (std::size_t k = 0; k < steps_.size(); ++k) {
    state[k] = steps_[k].state;
    covariance[k] = steps_[k].covariance;
  }
  // Rauch-Tung-Striebel with the identity transition: every state also learns from the future.
  for (std::size_t k = steps_.size(); options_.smooth && k-- > 1;) {
    const Step& next = steps_[k];
    if (next.restarted) continue;
    const SolutionCovariance gain = steps_[k - 1].covariance * next.predicted_covariance.inverse();
    state[k - 1] = steps_[k - 1].state + gain * (state[k] - next.predicted_state);
    covariance[k - 1] = steps_[k - 1].covariance +
                        gain * (covariance[k] - next.predicted_covariance) * gain.transpose();
  }
  std::vector<BodyEstimate> out;
  out.reserve(steps_.size());
  for (std::size_t k = 0; k < steps_.size(); ++k) {
    out.push_back(to_estimate(steps_[k], state[k], covariance[k]));
  }
  return out;
}

}  // namespace rave::motion
