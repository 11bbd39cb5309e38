#include "rave/pipeline/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include "rave/pipeline/gate.hpp"
#include "rave/pipeline/noise_model.hpp"
#include "rave/pipeline/zero_velocity.hpp"
#include "rave/plugins/abi_text.hpp"
#include "rave/plugins/validate.hpp"
#include "rave/sdk/doppler.hpp"
#include "rave/sdk/random.hpp"

namespace rave {

namespace {

// Thrown inside run_stages to end a scan as `failed` with a reason.
struct ScanFailure {
  std::string reason;
};

int scan_dimensions(const Scan& scan, int configured) {
  if (configured != 0) return configured;
  for (double z : scan.z) {
    if (z != 0.0) return 3;
  }
  return 2;
}

// A plugin's failure status as the scan's reason: "solver 'ls': invalid data: <its message>".
ScanFailure plugin_failure(const char* role, const std::string& id, rave_status status,
                           const std::string& message) {
  return {std::string(role) + " '" + id + "': " + plugin_status_name(status) + ": " +
          (message.empty() ? "no message" : message)};
}

// sum r r^T over the flagged detections, r = p/|p|, as sum p p^T / |p|^2: no square root, and
// the six sums vectorise.
Eigen::Matrix3d direction_normal_matrix(const Scan& scan, const BorrowedArray<uint8_t>& mask) {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  const double *px = scan.x.data(), *py = scan.y.data(), *pz = scan.z.data();
  const uint8_t* inlier = mask.data();
  const auto n = static_cast<uint32_t>(mask.size());
#pragma omp simd reduction(+ : xx, xy, xz, yy, yz, zz)
  for (uint32_t i = 0; i < n; ++i) {
    const double x = px[i], y = py[i], z = pz[i];
    const double w = inlier[i] != 0 ? 1.0 / (x * x + y * y + z * z) : 0.0;
    xx += w * x * x;
    xy += w * x * y;
    xz += w * x * z;
    yy += w * y * y;
    yz += w * y * z;
    zz += w * z * z;
  }
  Eigen::Matrix3d hth;
  hth << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return hth;
}

}  // namespace

const char* status_name(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::ok:
      return "ok";
    case EstimateStatus::zero_velocity:
      return "zero_velocity";
    case EstimateStatus::rejected:
      return "rejected";
    case EstimateStatus::failed:
      return "failed";
  }
  return "failed";
}

Pipeline::Pipeline(const Config& config, const PluginRegistry& registry)
    : options_(config.pipeline),
      rejector_(registry, config.pipeline.rejector, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, config.file),
      solver_(registry, config.pipeline.solver, RAVE_PLUGIN_KIND_SOLVER, config.file),
      filter_(config.pipeline.filter) {}

ScanEstimate Pipeline::process(const Scan& scan, uint64_t scan_index) {
  const auto start = std::chrono::steady_clock::now();
  ScanEstimate out;
  out.stamp = scan.stamp;
  out.points = static_cast<uint32_t>(scan.size());
  out.inlier_mask.assign(scan.size(), 0);
  try {
    run_stages(scan, scan_index, out);
  } catch (const ScanFailure& failure) {
    out.status = EstimateStatus::failed;
    out.velocity.setConstant(NAN);
    out.covariance.setConstant(NAN);
    out.inliers = 0;
    std::fill(out.inlier_mask.begin(), out.inlier_mask.end(), uint8_t{0});
    out.failure = failure.reason;
  }
  out.runtime_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return out;
}

void Pipeline::run_stages(const Scan& scan, uint64_t scan_index, ScanEstimate& out) {
  const int dims = scan_dimensions(scan, options_.dimensions);
  out.dimensions = dims;
  gate(scan, dims, out);
  const std::optional<Eigen::Vector3d> prior = warm_start(dims);
  if (is_standstill(gated_.doppler, options_.zero_velocity,
                    prior ? std::optional<double>(prior->norm()) : std::nullopt, scratch_)) {
    report_standstill(scan, dims, out);
    return;
  }
  compute_noise_scales(prior);
  reject_outliers(dims, scan_index, prior, out);
  if (!choose_mode(scan, out)) return;
  check_inlier_geometry(dims);
  solve_on_inliers(dims, prior, out);
  report_solution(scan, dims, out);
  learn_noise(dims, out);
}

// The last accepted estimate (the paper's warm start), or with [selection] the motion model's
// prediction; the selector is made here for the scan's dimensions (again when they change).
std::optional<Eigen::Vector3d> Pipeline::warm_start(int dims) {
  if (!options_.selection.enabled) return filter_.last();
  if (!selector_ || selector_dims_ != dims) {
    const SelectionOptions& s = options_.selection;
    ModeSelectionOptions o;
    o.dimensions = dims;
    o.min_acceleration = s.min_acceleration;
    o.max_acceleration = s.max_acceleration;
    o.acceleration_gain = s.acceleration_gain;
    o.acceleration_window = static_cast<uint32_t>(s.acceleration_window);
    o.gate_chi2 = s.gate_chi2;
    o.min_inliers = static_cast<uint32_t>(s.min_inliers);
    o.relock_scans = static_cast<uint32_t>(s.relock_scans);
    o.max_gap_s = s.max_gap_s;
    o.weak_mode_gate = s.weak_mode_gate;
    o.gate_min_acceleration = s.gate_min_acceleration;
    selector_.emplace(o);
    selector_dims_ = dims;
  }
  return selector_->prediction();
}

void Pipeline::compute_noise_scales(const std::optional<Eigen::Vector3d>& prior) {
  if (!options_.noise.enabled) return;
  if (options_.noise.estimate && !noise_estimator_) noise_estimator_.emplace(options_.noise);
  noise_scales(gated_, noise_estimator_ ? noise_estimator_->current() : options_.noise, prior,
               row_scale_);
}

// [noise] estimate = true: an accepted scan's inliers at its own estimate teach the noise model.
void Pipeline::learn_noise(int dims, const ScanEstimate& out) {
  if (!noise_estimator_ || out.status != EstimateStatus::ok) return;
  noise_estimator_->update(gated_, BorrowedArray<uint8_t>(chosen_mask_.data(), out.gated),
                           solution_.velocity, row_scale_, dims);
}

void Pipeline::gate(const Scan& scan, int dims, ScanEstimate& out) {
  gate_scan(scan, options_.gate, gated_, gated_index_);
  const auto n = static_cast<uint32_t>(gated_.size());
  out.gated = n;
  // dims detections determine v exactly; one more is needed to estimate the noise at all.
  if (n < static_cast<uint32_t>(dims) + 1) {
    throw ScanFailure{std::to_string(n) + " detection(s) after gating, at least " +
                      std::to_string(dims + 1) + " needed in " + std::to_string(dims) + "-D"};
  }
}

// The motion model's choice among modes_; a refusal makes the scan `rejected` with the
// selector's reason (false).
bool Pipeline::choose_mode(double stamp, ScanEstimate& out) {
  try {
    choice_ = selector_->update(stamp, modes_);
  } catch (const std::invalid_argument& e) {
    throw ScanFailure{e.what()};
  }
  if (!choice_.refused()) return true;
  out.status = EstimateStatus::rejected;
  out.failure = choice_.reason;
  return false;
}

void Pipeline::report_standstill(const Scan& scan, int dims, ScanEstimate& out) {
  out.velocity.setZero();
  out.covariance.setConstant(NAN);
  const double s2 = options_.zero_velocity.sigma * options_.zero_velocity.sigma;
  out.covariance.topLeftCorner(dims, dims) = s2 * Eigen::MatrixXd::Identity(dims, dims);
  out.inliers = out.gated;
  for (uint32_t i = 0; i < out.gated; ++i) out.inlier_mask[gated_index_[i]] = 1;
  if (options_.selection.enabled) {
    // The standstill is the scan's one mode: the motion model sees it like any other.
    modes_.assign(1, Mode{});
    modes_[0].velocity.setZero();
    modes_[0].covariance = s2 * Eigen::Matrix3d::Identity();
    modes_[0].inliers = out.gated;
    if (!choose_mode(scan.stamp, out)) return;
  }
  out.status = filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::zero_velocity
                                                        : EstimateStatus::rejected;
  report_filtered(dims, out);
}

void Pipeline::reject_outliers(int dims, uint64_t scan_index,
                               const std::optional<Eigen::Vector3d>& prior, ScanEstimate& out) {
  RejectRequest request;
  request.scan = &gated_;
  request.dimensions = dims;
  request.prior = prior;
  request.seed = sdk::derive_seed(options_.seed, scan_index);
  if (options_.noise.enabled) request.row_scale = row_scale_;
  if (options_.selection.enabled) {
    request.max_hypotheses = static_cast<uint32_t>(options_.selection.modes);
    request.hypothesis_masks = true;
  }
  rejector_.reject(request, rejection_);
  out.rejector = rejection_.stats;
  if (!rejection_.ok()) {
    throw plugin_failure("rejector", rejector_.id(), rejection_.status, rejection_.error);
  }
  out.has_rejector_stats = true;
  if (std::string problem = validate_rejector_output(rejection_, dims); !problem.empty()) {
    throw ScanFailure{"rejector '" + rejector_.id() + "' " + problem};
  }
  if (rejection_.stats.inliers < static_cast<uint32_t>(dims)) {
    throw ScanFailure{"rejector '" + rejector_.id() + "' kept " +
                      std::to_string(rejection_.stats.inliers) + " inlier(s), at least " +
                      std::to_string(dims) + " needed"};
  }
}

// The rejector's modes as the selector sees them. A mode without a covariance (a 1.0 plugin)
// gets a wide one, (0.1 m/s)^2 I, and one without a log-likelihood its inlier count: such a
// plugin still works with [selection], with less evidence than the modes carry in 1.1.
void Pipeline::collect_modes() {
  modes_.clear();
  for (const Hypothesis& h : rejection_.hypotheses) {
    Mode mode;
    mode.velocity = h.solution.head<3>();
    const int p = selector_dims_;
    mode.covariance = Eigen::Matrix3d::Identity();
    if (h.covariance.rows() == 3 && h.covariance.topLeftCorner(p, p).allFinite()) {
      mode.covariance.topLeftCorner(p, p) = h.covariance.topLeftCorner(p, p);
    } else {
      mode.covariance.topLeftCorner(p, p) = 0.01 * Eigen::MatrixXd::Identity(p, p);
    }
    mode.log_likelihood = std::isfinite(h.log_likelihood) ? h.log_likelihood : h.inliers;
    mode.inliers = h.inliers;
    modes_.push_back(mode);
  }
}

// Without [selection], the rejector's answer; with it, the mode the motion model chooses. A
// refused scan ends here as `rejected` with the best consensus mode as the refused estimate.
bool Pipeline::choose_mode(const Scan& scan, ScanEstimate& out) {
  chosen_mask_ = rejection_.mask;
  chosen_velocity_ = rejection_.velocity;
  chosen_inliers_ = rejection_.stats.inliers;
  if (!options_.selection.enabled) return true;
  collect_modes();
  if (!choose_mode(scan.stamp, out)) {
    out.velocity = rejection_.velocity;
    out.inliers = rejection_.stats.inliers;
    for (uint32_t i = 0; i < out.gated; ++i) out.inlier_mask[gated_index_[i]] = rejection_.mask[i];
    return false;
  }
  const Hypothesis& mode = rejection_.hypotheses[static_cast<std::size_t>(choice_.mode)];
  if (choice_.mode > 0 && !mode.mask.empty()) chosen_mask_ = mode.mask;
  chosen_velocity_ = mode.solution.head<3>();
  chosen_inliers_ = mode.inliers;
  return true;
}

// Degenerate geometry: the inlier directions must span the velocity space well enough.
void Pipeline::check_inlier_geometry(int dims) const {
  const auto [lo, hi] = sdk::eigenvalue_range(direction_normal_matrix(gated_, chosen_mask_), dims);
  if (!(lo > 0.0) || hi / lo > options_.max_condition_number) {
    throw ScanFailure{"degenerate geometry: condition number of the inliers' normal matrix " +
                      (lo > 0.0 ? std::to_string(hi / lo) : std::string("infinite")) +
                      " above pipeline.max_condition_number " +
                      std::to_string(options_.max_condition_number)};
  }
}

void Pipeline::solve_on_inliers(int dims, const std::optional<Eigen::Vector3d>& prior,
                                ScanEstimate& out) {
  SolveRequest request;
  request.scan = &gated_;
  request.dimensions = dims;
  request.inlier_mask = chosen_mask_;
  if (options_.noise.enabled) request.row_scale = row_scale_;
  // Warm start: a rejector's estimate comes from this very scan, so it beats the prior. But a
  // rejector that kept every detection (`none`) returns plain LS over the outliers too, a start
  // from which a non-convex loss such as Cauchy can fall into the wrong minimum: then the last
  // accepted estimate (the paper's warm start) is the better starting point.
  const bool rejected_nothing = rejection_.stats.termination == RAVE_TERMINATION_ALL_INLIERS;
  request.initial_velocity = rejected_nothing && prior ? *prior : chosen_velocity_;
  solver_.solve(request, solution_);
  out.solver = solution_.stats;
  if (!solution_.ok()) {
    throw plugin_failure("solver", solver_.id(), solution_.status, solution_.error);
  }
  out.has_solver_stats = true;
  if (std::string problem = validate_solver_output(solution_, dims); !problem.empty()) {
    throw ScanFailure{"solver '" + solver_.id() + "' " + problem};
  }
}

void Pipeline::report_solution(const Scan& scan, int dims, ScanEstimate& out) {
  out.velocity = solution_.velocity;
  if (dims == 2) out.velocity.z() = 0.0;
  out.covariance.setConstant(NAN);
  out.covariance.topLeftCorner(dims, dims) = solution_.covariance.topLeftCorner(dims, dims);
  out.inliers = chosen_inliers_;
  for (uint32_t i = 0; i < out.gated; ++i) out.inlier_mask[gated_index_[i]] = chosen_mask_[i];
  out.status =
      filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::ok : EstimateStatus::rejected;
  report_filtered(dims, out);
}

// [selection] output = "filtered": the motion model's estimate after this scan instead of the
// scan's own.
void Pipeline::report_filtered(int dims, ScanEstimate& out) const {
  if (!options_.selection.enabled || options_.selection.output != OutputKind::filtered) return;
  out.velocity = choice_.filtered_velocity;
  if (dims == 2) out.velocity.z() = 0.0;
  out.covariance.setConstant(NAN);
  out.covariance.topLeftCorner(dims, dims) = choice_.filtered_covariance.topLeftCorner(dims, dims);
}

}  // namespace rave
