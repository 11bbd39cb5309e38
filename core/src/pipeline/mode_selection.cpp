// Temporal choice among a scan's modes (rave/pipeline/mode_selection.hpp).
#include "rave/pipeline/mode_selection.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rave {

namespace {

// The observable block (2 x 2 or 3 x 3) in storage of 3 x 3: dynamic-size arithmetic without a
// heap allocation, several times per scan.
using ObservableBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;

[[noreturn]] void bad_option(const char* field, const char* expected, double found) {
  throw std::invalid_argument(std::string("ModeSelectionOptions::") + field + ": expected " +
                              expected + ", found " + std::to_string(found));
}

// The index of the mode with the largest consensus log-likelihood among those with enough
// inliers (all of them when none has), -1 when there are none.
int best_consensus(const std::vector<Mode>& modes, uint32_t min_inliers) {
  int best = -1;
  for (int pass = 0; pass < 2 && best < 0; ++pass) {
    for (std::size_t m = 0; m < modes.size(); ++m) {
      if (pass == 0 && modes[m].inliers < min_inliers) continue;
      if (best < 0 ||
          modes[m].log_likelihood > modes[static_cast<std::size_t>(best)].log_likelihood) {
        best = static_cast<int>(m);
      }
    }
  }
  return best;
}

}  // namespace

void validate(const ModeSelectionOptions& o) {
  if (o.dimensions != 2 && o.dimensions != 3) bad_option("dimensions", "2 or 3", o.dimensions);
  if (!(o.min_acceleration > 0.0)) bad_option("min_acceleration", "> 0", o.min_acceleration);
  if (!(o.max_acceleration >= o.min_acceleration)) {
    bad_option("max_acceleration", ">= min_acceleration", o.max_acceleration);
  }
  if (!(o.acceleration_gain > 0.0)) bad_option("acceleration_gain", "> 0", o.acceleration_gain);
  if (o.acceleration_window < 2) bad_option("acceleration_window", ">= 2", o.acceleration_window);
  if (!(o.gate_chi2 >= 0.0)) bad_option("gate_chi2", ">= 0 (0: the 99.9 % quantile)", o.gate_chi2);
  if (o.relock_scans < 1) bad_option("relock_scans", ">= 1", o.relock_scans);
  if (!(o.max_gap_s > 0.0)) bad_option("max_gap_s", "> 0", o.max_gap_s);
  if (!(o.weak_mode_gate >= 0.0 && std::isfinite(o.weak_mode_gate))) {
    bad_option("weak_mode_gate", "a finite number >= 0 (0: off)", o.weak_mode_gate);
  }
  if (!(o.gate_min_acceleration >= 0.0 && std::isfinite(o.gate_min_acceleration))) {
    bad_option("gate_min_acceleration", "a finite number >= 0 (0: off)", o.gate_min_acceleration);
  }
}

const char* decision_name(ModeDecision decision) {
  switch (decision) {
    case ModeDecision::initialised:
      return "initialised";
    case ModeDecision::accepted:
      return "accepted";
    case ModeDecision::relocked:
      return "relocked";
    case ModeDecision::refused_no_consistent_mode:
      return "refused_no_consistent_mode";
    case ModeDecision::refused_few_inliers:
      return "refused_few_inliers";
    case ModeDecision::refused_no_modes:
      return "refused_no_modes";
    case ModeDecision::refused_weak_mode:
      return "refused_weak_mode";
  }
  return "unknown";
}

ModeSelector::ModeSelector(const ModeSelectionOptions& options) : options_(options) {
  validate(options_);
  gate_ = options_.gate_chi2 > 0.0   ? options_.gate_chi2
          : options_.dimensions == 2 ? 13.816
                                     : 16.266;
  stats_.process_acceleration = options_.max_acceleration;
}

double ModeSelector::process_acceleration() const {
  if (acceleration_sq_.size() < options_.acceleration_window) return options_.max_acceleration;
  const double mean = std::accumulate(acceleration_sq_.begin(), acceleration_sq_.end(), 0.0) /
                      static_cast<double>(acceleration_sq_.size());
  return std::clamp(options_.acceleration_gain * std::sqrt(mean), options_.min_acceleration,
                    options_.max_acceleration);
}

double ModeSelector::chi2(const Eigen::Vector3d& innovation,
                          const Eigen::Matrix3d& covariance) const {
  const int p = dims();
  const Eigen::LDLT<ObservableBlock> ldlt(covariance.topLeftCorner(p, p));
  if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return innovation.head(p).dot(ldlt.solve(innovation.head(p)));
}

// Why `mode` is refused as weak (see weak_mode_gate in the header), none when it is not.
std::optional<std::string> ModeSelector::weak_mode(const Mode& mode) const {
  if (options_.weak_mode_gate <= 0.0) return std::nullopt;
  const int p = dims();
  const double mode_trace = mode.covariance.topLeftCorner(p, p).trace();
  const double prediction_trace = covariance_.topLeftCorner(p, p).trace();
  if (!(mode_trace > prediction_trace)) return std::nullopt;
  const double d2 = chi2(mode.velocity - state_, covariance_);
  const double limit = options_.weak_mode_gate * gate_;
  if (d2 <= limit) return std::nullopt;
  char reason[200];
  std::snprintf(reason, sizeof reason,
                "the chosen mode is less certain than the prediction (covariance trace %.3g vs "
                "%.3g) and lies at chi-square %.3g from it, expected <= %.3g",
                mode_trace, prediction_trace, d2, limit);
  return std::string(reason);
}

// The acceleration between two accepted modes, per axis, with the part their own noise explains
// taken out (else the noise of a 10 Hz sensor would read as several m/s^2).
void ModeSelector::remember_acceleration(const Mode& mode, double dt) {
  if (has_last_mode_) {
    const int p = dims();
    const double change = (mode.velocity - last_mode_.velocity).head(p).squaredNorm();
    const double noise = (mode.covariance + last_mode_.covariance).topLeftCorner(p, p).trace();
    acceleration_sq_.push_back(std::max(0.0, change - noise) / (dt * dt) / p);
    if (acceleration_sq_.size() > options_.acceleration_window)
      acceleration_sq_.erase(acceleration_sq_.begin());
  }
  has_last_mode_ = true;
  last_mode_ = mode;
}

ModeChoice ModeSelector::initialise(double stamp, const std::vector<Mode>& modes,
                                    ModeDecision decision) {
  const int best = best_consensus(modes, options_.min_inliers);
  const Mode& mode = modes[static_cast<std::size_t>(best)];
  initialised_ = true;
  stamp_ = stamp;
  state_ = mode.velocity;
  covariance_ = mode.covariance;
  if (dims() == 2) state_.z() = 0.0;
  acceleration_sq_.clear();
  has_last_mode_ = true;
  last_mode_ = mode;
  challengers_ = 0;
  ++(decision == ModeDecision::relocked ? stats_.relocked : stats_.initialised);
  ModeChoice choice;
  choice.decision = decision;
  choice.mode = best;
  choice.filtered_velocity = state_;
  choice.filtered_covariance = covariance_;
  return choice;
}

// Counts this refused scan's best consensus as a challenger when it agrees with the previous
// refused scan's; true when `relock_scans` of them in a row agree.
bool ModeSelector::challenge(double stamp, const std::vector<Mode>& modes) {
  const int best = best_consensus(modes, options_.min_inliers);
  if (best < 0 || modes[static_cast<std::size_t>(best)].inliers < options_.min_inliers) {
    challengers_ = 0;
    return false;
  }
  const Mode& mode = modes[static_cast<std::size_t>(best)];
  const double a = options_.max_acceleration * (stamp - last_challenger_stamp_);
  const Eigen::Matrix3d spread =
      mode.covariance + last_challenger_.covariance + a * a * Eigen::Matrix3d::Identity();
  const bool agrees =
      challengers_ > 0 && chi2(mode.velocity - last_challenger_.velocity, spread) <= gate_;
  challengers_ = agrees ? challengers_ + 1 : 1;
  last_challenger_ = mode;
  last_challenger_stamp_ = stamp;
  return challengers_ >= options_.relock_scans;
}

ModeChoice ModeSelector::refuse(double stamp, const std::vector<Mode>& modes, ModeDecision decision,
                                std::string reason) {
  if (challenge(stamp, modes)) return initialise(stamp, modes, ModeDecision::relocked);
  ++(decision == ModeDecision::refused_few_inliers ? stats_.refused_few_inliers
     : decision == ModeDecision::refused_no_modes  ? stats_.refused_no_modes
     : decision == ModeDecision::refused_weak_mode ? stats_.refused_weak_mode
                                                   : stats_.refused_no_consistent_mode);
  ModeChoice choice;
  choice.decision = decision;
  choice.reason = std::move(reason);
  choice.filtered_velocity = state_;
  choice.filtered_covariance = covariance_;
  return choice;
}

ModeChoice ModeSelector::update(double stamp, const std::vector<Mode>& modes) {
  if (initialised_ && !(stamp > stamp_)) {
    throw std::invalid_argument("ModeSelector::update: stamp " + std::to_string(stamp) +
                                " is not after the previous " + std::to_string(stamp_));
  }
  ++stats_.scans;
  if (modes.empty()) {
    if (!initialised_) {
      ++stats_.refused_no_modes;
      return ModeChoice{.reason = "no candidate modes"};
    }
  } else if (!initialised_ || stamp - stamp_ > options_.max_gap_s) {
    return initialise(stamp, modes, ModeDecision::initialised);
  }
  // Predict: constant velocity, white acceleration of std a over dt.
  const double dt = stamp - stamp_;
  const double a = process_acceleration();
  stats_.process_acceleration = a;
  stamp_ = stamp;
  covariance_ += (a * dt) * (a * dt) * Eigen::Matrix3d::Identity();
  if (modes.empty())
    return refuse(stamp, modes, ModeDecision::refused_no_modes, "no candidate modes");

  int chosen = -1;
  double chosen_score = -std::numeric_limits<double>::infinity(), chosen_chi2 = 0.0;
  const int p = dims();
  const double g = options_.gate_min_acceleration;
  const Eigen::Matrix3d gated_prediction =
      covariance_ + std::max(0.0, g * g - a * a) * dt * dt * Eigen::Matrix3d::Identity();
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const Eigen::Matrix3d s = gated_prediction + modes[m].covariance;
    const double d2 = chi2(modes[m].velocity - state_, s);
    if (!(d2 <= gate_)) continue;
    const double log_det = std::log(s.topLeftCorner(p, p).determinant());
    const double score = modes[m].log_likelihood - 0.5 * (d2 + log_det);
    if (score > chosen_score) {
      chosen = static_cast<int>(m);
      chosen_score = score;
      chosen_chi2 = d2;
    }
  }
  if (chosen < 0) {
    return refuse(stamp, modes, ModeDecision::refused_no_consistent_mode,
                  "no mode within the gate of the prediction");
  }
  const Mode& mode = modes[static_cast<std::size_t>(chosen)];
  if (const std::optional<std::string> weak = weak_mode(mode)) {
    return refuse(stamp, modes, ModeDecision::refused_weak_mode, *weak);
  }
  if (mode.inliers < options_.min_inliers) {
    return refuse(stamp, modes, ModeDecision::refused_few_inliers,
                  "the consistent mode has " + std::to_string(mode.inliers) +
                      " inliers, expected >= " + std::to_string(options_.min_inliers));
  }
  // Kalman update on the observable axes, Joseph form (stays symmetric positive definite).
  const ObservableBlock s = (covariance_ + mode.covariance).topLeftCorner(p, p);
  const ObservableBlock gain = covariance_.topLeftCorner(p, p) * s.inverse();
  const ObservableBlock i_k = ObservableBlock::Identity(p, p) - gain;
  state_.head(p) += gain * (mode.velocity - state_).head(p);
  covariance_.topLeftCorner(p, p) = i_k * covariance_.topLeftCorner(p, p) * i_k.transpose() +
                                    gain * mode.covariance.topLeftCorner(p, p) * gain.transpose();
  remember_acceleration(mode, dt);
  challengers_ = 0;
  ++stats_.accepted;
  ModeChoice choice;
  choice.decision = ModeDecision::accepted;
  choice.mode = chosen;
  choice.innovation_chi2 = chosen_chi2;
  choice.filtered_velocity = state_;
  choice.filtered_covariance = covariance_;
  return choice;
}

}  // namespace rave
