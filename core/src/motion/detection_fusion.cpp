#include "rave/motion/detection_fusion.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "rave/pipeline/gate.hpp"
#include "rave/pipeline/zero_velocity.hpp"
#include "rave/plugins/abi_text.hpp"
#include "rave/sdk/random.hpp"

namespace rave::motion {

namespace {

// The inliers' normal matrix A^T A, scaled to a unit diagonal (the unknowns have different
// units), is invertible and no worse conditioned than `max_condition`: else "" is not returned.
std::string inlier_geometry_problem(const RigModel& model, const std::vector<uint8_t>& mask,
                                    double max_condition) {
  const int n = model.unknowns();
  SolutionCovariance normal = SolutionCovariance::Zero(n, n);
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (mask[i] == 0) continue;
    const Eigen::Map<const Solution> a(model.row(i).data(), n);
    normal += a * a.transpose();
  }
  const Solution scale = normal.diagonal().cwiseSqrt().cwiseInverse();
  if (!scale.allFinite()) return "an unknown no inlier row constrains";
  const SolutionCovariance scaled = scale.asDiagonal() * normal * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<SolutionCovariance> eigen(scaled, Eigen::EigenvaluesOnly);
  const double lo = eigen.eigenvalues()(0), hi = eigen.eigenvalues()(n - 1);
  if (lo > 0.0 && hi / lo <= max_condition) return "";
  return "degenerate geometry: condition number of the inliers' scaled normal matrix " +
         (lo > 0.0 ? std::to_string(hi / lo) : std::string("infinite")) +
         " above pipeline.max_condition_number " + std::to_string(max_condition);
}

void require(bool ok, const char* field, const std::string& expected, double found) {
  if (!ok) {
    throw std::invalid_argument(std::string("detection fusion: ") + field + ": expected " +
                                expected + ", found " + std::to_string(found));
  }
}

}  // namespace

void validate(const DetectionFusionOptions& options) {
  require(options.window >= 0.0 && std::isfinite(options.window), "window", "a finite number >= 0",
          options.window);
  require(options.floor_speed_sigma >= 0.0, "floor_speed_sigma", ">= 0", options.floor_speed_sigma);
  require(options.floor_angular_sigma >= 0.0, "floor_angular_sigma", ">= 0",
          options.floor_angular_sigma);
  validate(options.motion_model);
}

DetectionFusion::DetectionFusion(const Config& config, const PluginRegistry& registry,
                                 const Rig& rig, BodyAxes axes,
                                 const DetectionFusionOptions& options)
    : DetectionFusion(
          PluginInstance(registry, config.pipeline.rejector, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
                         config.file),
          PluginInstance(registry, config.pipeline.solver, RAVE_PLUGIN_KIND_SOLVER, config.file),
          config.pipeline, rig, axes, options) {}

DetectionFusion::DetectionFusion(PluginInstance rejector, PluginInstance solver,
                                 const PipelineOptions& pipeline, const Rig& rig, BodyAxes axes,
                                 const DetectionFusionOptions& options)
    : rig_(rig),
      pipeline_(pipeline),
      options_(options),
      rejector_(std::move(rejector)),
      solver_(std::move(solver)),
      filter_(axes, options.motion_model),
      model_(axes) {
  validate(options);
  for (const PluginInstance* plugin : {&rejector_, &solver_}) {
    if (!plugin->has_capability(RAVE_CAPABILITY_LINEAR_MODEL)) {
      throw PluginError("plugin '" + plugin->id() +
                        "' cannot estimate a rig's motion: the multi-radar estimator passes a "
                        "linear model (ABI 1.1, RAVE_CAPABILITY_LINEAR_MODEL), which it does not "
                        "announce");
    }
  }
}

const FusedStep& DetectionFusion::step(double stamp, std::span<const RigScan* const> window,
                                       uint64_t step_index) {
  last_ = FusedStep{};
  last_.stamp = stamp;
  const std::optional<BodyPrediction> prediction = filter_.predict(stamp);
  build_model(stamp, window, prediction);
  const std::optional<double> prior_speed =
      prediction && prediction->well_determined
          ? std::optional<double>(prediction->state.head<2>().norm())
          : std::nullopt;
  const std::span<const double> doppler = model_.detections().doppler;
  if (model_.size() > static_cast<std::size_t>(model_.unknowns()) &&
      is_standstill(doppler, pipeline_.zero_velocity, prior_speed, scratch_)) {
    last_.solved = report_standstill();
  } else {
    last_.solved = solve(step_index, prediction);
  }
  if (last_.solved) {
    add_floor_and_overlap(window, stamp);
    last_.accepted =
        filter_.step(stamp, &last_.solution, &last_.covariance, last_.radars, last_.scans);
    if (!last_.accepted) last_.failure = "refused by the motion model's gate";
    if (const std::optional<double> rate = gyro_.rate_at(stamp); last_.accepted && rate) {
      filter_.measure_yaw_rate(*rate, gyro_.sigma);
    }
  } else {
    filter_.step(stamp, nullptr, nullptr);
  }
  return last_;
}

void DetectionFusion::build_model(double stamp, std::span<const RigScan* const> window,
                                  const std::optional<BodyPrediction>& prediction) {
  model_.clear();
  const Solution rate = options_.propagate && prediction && prediction->well_determined
                            ? prediction->rate
                            : Solution();
  std::set<uint32_t> radars;
  for (const RigScan* scan : window) {
    model_.add_scan(rig_.radars[scan->radar], scan->radar, scan->scan, scan->scan.stamp - stamp,
                    rate);
    radars.insert(scan->radar);
  }
  last_.scans = static_cast<uint32_t>(window.size());
  last_.radars = static_cast<uint32_t>(radars.size());
  last_.rows = static_cast<uint32_t>(model_.size());
}

bool DetectionFusion::report_standstill() {
  const int n = model_.unknowns();
  last_.standstill = true;
  last_.solution = Solution::Zero(n);
  const double s2 = pipeline_.zero_velocity.sigma * pipeline_.zero_velocity.sigma;
  last_.covariance = s2 * SolutionCovariance::Identity(n, n);
  last_.inliers = last_.rows;
  return true;
}

bool DetectionFusion::solve(uint64_t step_index, const std::optional<BodyPrediction>& prediction) {
  const int n = model_.unknowns();
  if (model_.size() < static_cast<std::size_t>(n) + 1) {
    last_.failure = std::to_string(model_.size()) + " row(s) in the window, at least " +
                    std::to_string(n + 1) + " needed";
    return false;
  }
  const LinearModelView view = model_.view();
  const int dims = model_.axes() == BodyAxes::planar ? 2 : 3;
  RejectRequest reject;
  reject.scan = &model_.detections();
  reject.dimensions = dims;
  reject.model = &view;
  if (prediction && prediction->well_determined) reject.prior_solution = prediction->state;
  reject.seed = sdk::derive_seed(pipeline_.seed, step_index);
  rejector_.reject(reject, rejection_);
  if (!rejection_.ok()) {
    last_.failure = "rejector '" + rejector_.id() + "': " + plugin_status_name(rejection_.status) +
                    ": " + rejection_.error;
    return false;
  }
  last_.inliers = rejection_.stats.inliers;
  if (std::string problem =
          inlier_geometry_problem(model_, rejection_.mask, pipeline_.max_condition_number);
      !problem.empty()) {
    last_.failure = problem;
    return false;
  }
  SolveRequest solve;
  solve.scan = &model_.detections();
  solve.dimensions = dims;
  solve.model = &view;
  solve.inlier_mask = rejection_.mask;
  solve.initial_solution = rejection_.solution;
  solver_.solve(solve, solution_);
  if (!solution_.ok()) {
    last_.failure = "solver '" + solver_.id() + "': " + plugin_status_name(solution_.status) +
                    ": " + solution_.error;
    return false;
  }
  if (solution_.solution.size() != n || !solution_.solution.allFinite() ||
      !solution_.solution_covariance.allFinite()) {
    last_.failure = "solver '" + solver_.id() + "' gave no finite solution with a covariance";
    return false;
  }
  last_.solution = solution_.solution;
  last_.covariance = solution_.solution_covariance;
  return true;
}

void DetectionFusion::add_floor_and_overlap(std::span<const RigScan* const> window, double stamp) {
  const auto at_step = static_cast<double>(std::count_if(
      window.begin(), window.end(), [&](const RigScan* s) { return s->scan.stamp == stamp; }));
  const double overlap = at_step > 0.0 ? static_cast<double>(window.size()) / at_step : 1.0;
  last_.covariance *= overlap;
  for (int k = 0; k < last_.covariance.rows(); ++k) {
    const double floor = is_angular_unknown(model_.axes(), k) ? options_.floor_angular_sigma
                                                              : options_.floor_speed_sigma;
    last_.covariance(k, k) += floor * floor;
  }
}

std::vector<RigScan> gate_rig_scans(const PipelineOptions& pipeline,
                                    std::span<const std::vector<Scan>> scans) {
  std::vector<RigScan> out;
  std::vector<uint32_t> kept_index;
  for (std::size_t r = 0; r < scans.size(); ++r) {
    for (const Scan& scan : scans[r]) {
      RigScan& gated = out.emplace_back();
      gated.radar = static_cast<uint32_t>(r);
      gate_scan(scan, pipeline.gate, gated.scan, kept_index);
      gated.scan.stamp = scan.stamp;
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const RigScan& a, const RigScan& b) {
    return a.scan.stamp < b.scan.stamp || (a.scan.stamp == b.scan.stamp && a.radar < b.radar);
  });
  return out;
}

std::vector<BodyEstimate> fuse_detections(DetectionFusion& fusion, std::span<const RigScan> scans) {
  const double window = fusion.options().window;
  std::vector<const RigScan*> in_window;
  std::size_t first = 0, last = 0;
  uint64_t step_index = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const double stamp = scans[k].scan.stamp;
    if (k > 0 && stamp == scans[k - 1].scan.stamp) continue;
    while (first < scans.size() && scans[first].scan.stamp < stamp - window) ++first;
    while (last < scans.size() && scans[last].scan.stamp <= stamp + window) ++last;
    in_window.clear();
    for (std::size_t j = first; j < last; ++j) in_window.push_back(&scans[j]);
    fusion.step(stamp, in_window, step_index++);
  }
  return fusion.finish();
}

}  // namespace rave::motion
