#include "rave/pipeline/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include "rave/pipeline/gate.hpp"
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
Eigen::Matrix3d direction_normal_matrix(const Scan& scan, const std::vector<uint8_t>& mask) {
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
  const std::optional<Eigen::Vector3d> prior = filter_.last();
  if (is_standstill(gated_.doppler, options_.zero_velocity,
                    prior ? std::optional<double>(prior->norm()) : std::nullopt, scratch_)) {
    report_standstill(scan, dims, out);
    return;
  }
  reject_outliers(dims, scan_index, prior, out);
  check_inlier_geometry(dims);
  solve_on_inliers(dims, prior, out);
  report_solution(scan, dims, out);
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

void Pipeline::report_standstill(const Scan& scan, int dims, ScanEstimate& out) {
  out.velocity.setZero();
  out.covariance.setConstant(NAN);
  const double s2 = options_.zero_velocity.sigma * options_.zero_velocity.sigma;
  out.covariance.topLeftCorner(dims, dims) = s2 * Eigen::MatrixXd::Identity(dims, dims);
  out.inliers = out.gated;
  for (uint32_t i = 0; i < out.gated; ++i) out.inlier_mask[gated_index_[i]] = 1;
  out.status = filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::zero_velocity
                                                        : EstimateStatus::rejected;
}

void Pipeline::reject_outliers(int dims, uint64_t scan_index,
                               const std::optional<Eigen::Vector3d>& prior, ScanEstimate& out) {
  RejectRequest request;
  request.scan = &gated_;
  request.dimensions = dims;
  request.prior = prior;
  request.seed = sdk::derive_seed(options_.seed, scan_index);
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

// Degenerate geometry: the inlier directions must span the velocity space well enough.
void Pipeline::check_inlier_geometry(int dims) const {
  const auto [lo, hi] =
      sdk::eigenvalue_range(direction_normal_matrix(gated_, rejection_.mask), dims);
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
  request.inlier_mask = rejection_.mask;
  // Warm start: a rejector's estimate comes from this very scan, so it beats the prior. But a
  // rejector that kept every detection (`none`) returns plain LS over the outliers too, a start
  // from which a non-convex loss such as Cauchy can fall into the wrong minimum: then the last
  // accepted estimate (the paper's warm start) is the better starting point.
  const bool rejected_nothing = rejection_.stats.termination == RAVE_TERMINATION_ALL_INLIERS;
  request.initial_velocity = rejected_nothing && prior ? *prior : rejection_.velocity;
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
  out.inliers = rejection_.stats.inliers;
  for (uint32_t i = 0; i < out.gated; ++i) out.inlier_mask[gated_index_[i]] = rejection_.mask[i];
  out.status =
      filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::ok : EstimateStatus::rejected;
}

}  // namespace rave
