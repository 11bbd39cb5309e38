#include "rave/pipeline/pipeline.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include "rave/pipeline/gate.hpp"
#include "rave/pipeline/zero_velocity.hpp"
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

// The host checks what a plugin returns before trusting it (a broken plugin must never produce
// a silently wrong number).
void check_velocity(const double (&v)[3], int dims, const std::string& plugin) {
  for (int k = 0; k < dims; ++k) {
    if (!std::isfinite(v[k])) {
      throw ScanFailure{"plugin '" + plugin + "' returned a NaN or infinite velocity"};
    }
  }
}

void check_covariance(const Eigen::Matrix3d& cov, int dims, const std::string& plugin) {
  Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
  block.topLeftCorner(dims, dims) = cov.topLeftCorner(dims, dims);
  if (block.hasNaN()) return;  // no redundancy (n == dims): the covariance is unknown, not wrong
  if (!block.allFinite()) {
    throw ScanFailure{"plugin '" + plugin + "' returned an infinite covariance"};
  }
  const double scale = std::max(block.cwiseAbs().maxCoeff(), 1e-300);
  if ((block - block.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw ScanFailure{"plugin '" + plugin + "' returned a covariance that is not symmetric"};
  }
  if (sdk::eigenvalue_range(block, dims).min < -1e-9 * scale) {
    throw ScanFailure{"plugin '" + plugin +
                      "' returned a covariance that is not positive semi-definite"};
  }
}

std::string status_text(rave_status status) {
  switch (status) {
    case RAVE_STATUS_TOO_FEW_DETECTIONS: return "too few detections";
    case RAVE_STATUS_DEGENERATE: return "degenerate geometry";
    case RAVE_STATUS_INVALID_DATA: return "invalid data";
    case RAVE_STATUS_NOT_CONVERGED: return "not converged";
    case RAVE_STATUS_INVALID_ARGUMENT: return "invalid argument";
    case RAVE_STATUS_INVALID_CONFIG: return "invalid configuration";
    default: return "error " + std::to_string(status);
  }
}

}  // namespace

const char* status_name(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::ok: return "ok";
    case EstimateStatus::zero_velocity: return "zero_velocity";
    case EstimateStatus::rejected: return "rejected";
    case EstimateStatus::failed: return "failed";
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

  gate_scan(scan, options_.gate, gated_, gated_index_);
  const auto n = static_cast<uint32_t>(gated_.size());
  out.gated = n;
  // dims detections determine v exactly; one more is needed to estimate the noise at all.
  if (n < static_cast<uint32_t>(dims) + 1) {
    throw ScanFailure{std::to_string(n) + " detection(s) after gating, at least " +
                      std::to_string(dims + 1) + " needed in " + std::to_string(dims) + "-D"};
  }

  const std::optional<Eigen::Vector3d> prior = filter_.last();
  if (is_standstill(gated_.doppler, options_.zero_velocity,
                    prior ? std::optional<double>(prior->norm()) : std::nullopt, scratch_)) {
    out.velocity.setZero();
    out.covariance.setConstant(NAN);
    const double s2 = options_.zero_velocity.sigma * options_.zero_velocity.sigma;
    out.covariance.topLeftCorner(dims, dims) = s2 * Eigen::MatrixXd::Identity(dims, dims);
    out.inliers = n;
    for (uint32_t i = 0; i < n; ++i) out.inlier_mask[gated_index_[i]] = 1;
    out.status = filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::zero_velocity
                                                          : EstimateStatus::rejected;
    return;
  }

  const rave_detections detections = gated_.view();
  rave_rejector_input rin{};
  rin.struct_size = sizeof rin;
  rin.dimensions = static_cast<uint32_t>(dims);
  rin.detections = detections;
  if (prior) {
    rin.has_prior = 1;
    for (int k = 0; k < 3; ++k) rin.prior_velocity[k] = (*prior)(k);
  }
  rin.seed = sdk::derive_seed(options_.seed, scan_index);
  mask_.assign(n, 0);
  rave_rejector_output rout{};
  rout.struct_size = sizeof rout;
  rout.mask_capacity = n;
  rout.inlier_mask = mask_.data();
  out.rejector.struct_size = sizeof out.rejector;
  rave_plugin_instance* rejector = rejector_.get();
  const rave_status rs = rejector->reject(rejector, &rin, &rout, &out.rejector);
  if (rs != RAVE_STATUS_OK) {
    throw ScanFailure{"rejector '" + rejector_.id() + "': " + status_text(rs) + ": " +
                      rejector_.last_error()};
  }
  out.has_rejector_stats = true;
  check_velocity(rout.velocity, dims, rejector_.id());
  uint32_t inliers = 0;
  for (uint32_t i = 0; i < n; ++i) inliers += mask_[i] != 0 ? 1u : 0u;
  if (inliers != out.rejector.inliers) {
    throw ScanFailure{"rejector '" + rejector_.id() + "' reported " +
                      std::to_string(out.rejector.inliers) + " inliers but its mask holds " +
                      std::to_string(inliers)};
  }
  if (inliers < static_cast<uint32_t>(dims)) {
    throw ScanFailure{"rejector '" + rejector_.id() + "' kept " + std::to_string(inliers) +
                      " inlier(s), at least " + std::to_string(dims) + " needed"};
  }

  // Degenerate geometry: the inlier directions must span the velocity space well enough.
  // sum r r^T over the inliers, r = p/|p|, as sum p p^T / |p|^2: no square root, and the six
  // sums vectorise.
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  const double *px = gated_.x.data(), *py = gated_.y.data(), *pz = gated_.z.data();
  const uint8_t* inlier = mask_.data();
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
  const auto [lo, hi] = sdk::eigenvalue_range(hth, dims);
  if (!(lo > 0.0) || hi / lo > options_.max_condition_number) {
    throw ScanFailure{"degenerate geometry: condition number of the inliers' normal matrix " +
                      (lo > 0.0 ? std::to_string(hi / lo) : std::string("infinite")) +
                      " above pipeline.max_condition_number " +
                      std::to_string(options_.max_condition_number)};
  }

  rave_solver_input sin{};
  sin.struct_size = sizeof sin;
  sin.dimensions = static_cast<uint32_t>(dims);
  sin.detections = detections;
  sin.inlier_mask = mask_.data();
  // Warm start: a rejector's estimate comes from this very scan, so it beats the prior. But a
  // rejector that kept every detection (`none`) returns plain LS over the outliers too, a start
  // from which a non-convex loss such as Cauchy can fall into the wrong minimum: then the last
  // accepted estimate (the paper's warm start) is the better starting point.
  const bool rejected_nothing = out.rejector.termination == RAVE_TERMINATION_ALL_INLIERS;
  for (int k = 0; k < 3; ++k) {
    sin.initial_velocity[k] = rejected_nothing && prior ? (*prior)(k) : rout.velocity[k];
  }
  rave_solver_output sout{};
  sout.struct_size = sizeof sout;
  out.solver.struct_size = sizeof out.solver;
  rave_plugin_instance* solver = solver_.get();
  const rave_status ss = solver->solve(solver, &sin, &sout, &out.solver);
  if (ss != RAVE_STATUS_OK) {
    throw ScanFailure{"solver '" + solver_.id() + "': " + status_text(ss) + ": " +
                      solver_.last_error()};
  }
  out.has_solver_stats = true;
  check_velocity(sout.velocity, dims, solver_.id());
  Eigen::Matrix3d cov;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cov(r, c) = sout.covariance[3 * r + c];
  }
  check_covariance(cov, dims, solver_.id());

  out.velocity = Eigen::Vector3d(sout.velocity[0], sout.velocity[1], dims == 3 ? sout.velocity[2] : 0.0);
  out.covariance.setConstant(NAN);
  out.covariance.topLeftCorner(dims, dims) = cov.topLeftCorner(dims, dims);
  out.inliers = inliers;
  for (uint32_t i = 0; i < n; ++i) out.inlier_mask[gated_index_[i]] = mask_[i];
  out.status = filter_.accept(scan.stamp, out.velocity) ? EstimateStatus::ok : EstimateStatus::rejected;
}

}  // namespace rave
