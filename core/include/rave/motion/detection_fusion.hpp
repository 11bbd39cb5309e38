// rave/motion/detection_fusion.hpp - the multi-radar estimator: all radars' detections in one
// robust problem for the body motion, one problem per output step (issue 14).
//
//   per scan (once): gate (the config's [gate])
//   per output step t (every distinct scan stamp of the rig, fusion.hpp's output_steps):
//     the scans of every radar within [t - window, t + window]
//       -> RigModel (rig_model.hpp: rows from each radar's mounting, propagated to t with the
//          motion model's rate when `propagate`)
//       -> standstill test (the config's [zero_velocity] on the window's Doppler)
//       -> reject (the config's [rejector], prior = the motion model's prediction)
//       -> solve (the config's [solver], on the inliers, from the rejector's solution)
//       -> BodyFilter step (body_filter.hpp: the solution as a measurement, refused when it
//          contradicts the prediction)
//   at the end: BodyFilter::finish (the smoother) -> one BodyEstimate per step
//
// The rejector and solver are plugins called through PluginInstance with a LinearModelView
// (ABI 1.1, RAVE_CAPABILITY_LINEAR_MODEL): any plugin that serves linear models serves a rig.
//
// Overlapping windows: a scan is in about (window scans / new scans) consecutive problems, so
// each step's covariance is multiplied by that ratio before the filter sees it: the filter
// counts each scan's information about once.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/motion/body_filter.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/rig_model.hpp"
#include "rave/plugins/client.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

struct DetectionFusionOptions {
  double window = 0.040;  // [s]: scans within +-window of a step are in its problem
  // Propagate each scan's rows to t with the motion model's rate (else constant motion within
  // the window). Measured in docs/vehicle-motion.md: slightly better yaw rate on all three rigs.
  bool propagate = true;
  // Added to the solver's covariance diagonal, as standard deviations [m/s] and [rad/s]: the
  // least-squares covariance knows nothing of the model errors (mounting, timing, multipath).
  double floor_speed_sigma = 0.02;
  double floor_angular_sigma = 0.005;
  BodyFilterOptions motion_model;
};

// Throws std::invalid_argument naming the bad field.
void validate(const DetectionFusionOptions& options);

// One scan of the rig after the gate.
struct RigScan {
  uint32_t radar = 0;  // index into Rig::radars
  Scan scan;
};

// What one output step did.
struct FusedStep {
  double stamp = 0.0;
  bool solved = false;      // the problem gave a solution (else the reason)
  bool standstill = false;  // the window's Doppler said standstill
  bool accepted = false;    // the motion model took it
  std::string failure;      // why not solved, or why refused
  uint32_t scans = 0, radars = 0, rows = 0, inliers = 0;
  Solution solution;
  SolutionCovariance covariance;
};

class DetectionFusion {
 public:
  // Creates the config's rejector and solver (InputError / PluginError naming the config's file
  // and line, or a plugin that cannot serve a linear model).
  DetectionFusion(const Config& config, const PluginRegistry& registry, const Rig& rig,
                  BodyAxes axes, const DetectionFusionOptions& options = {});
  // The same with instances made elsewhere (a test's in-process plugins); `pipeline` gives the
  // seed, the zero-velocity test and max_condition_number. Throws PluginError when either
  // cannot serve a linear model.
  DetectionFusion(PluginInstance rejector, PluginInstance solver, const PipelineOptions& pipeline,
                  const Rig& rig, BodyAxes axes, const DetectionFusionOptions& options = {});

  // One output step at `stamp` (not before the previous) from `window`, the gated scans of the
  // step's window (radars in any order). `step_index` seeds the rejector.
  const FusedStep& step(double stamp, std::span<const RigScan* const> window, uint64_t step_index);
  // Every step so far, through the smoother when options.motion_model.smooth.
  std::vector<BodyEstimate> finish() const { return filter_.finish(); }
  const DetectionFusionOptions& options() const { return options_; }
  // From the next step on, every accepted step also measures wz with `gyro` (its samples must
  // outlive the fusion's steps).
  void use_gyro(const GyroMeasurement& gyro) { gyro_ = gyro; }
  // Forgets the motion model's history (a new sequence).
  void reset() { filter_ = BodyFilter(model_.axes(), options_.motion_model); }

 private:
  void build_model(double stamp, std::span<const RigScan* const> window,
                   const std::optional<BodyPrediction>& prediction);
  bool solve(uint64_t step_index, const std::optional<BodyPrediction>& prediction);
  bool report_standstill();
  void add_floor_and_overlap(std::span<const RigScan* const> window, double stamp);

  const Rig& rig_;
  PipelineOptions pipeline_;
  DetectionFusionOptions options_;
  PluginInstance rejector_;
  PluginInstance solver_;
  BodyFilter filter_;
  GyroMeasurement gyro_;
  RigModel model_;
  FusedStep last_;
  RejectResult rejection_;
  SolveResult solution_;
  std::vector<double> scratch_;
};

// Gates every scan of every radar (scans[r] of radar r) with the config's [gate]; the result is
// in time order (ties in radar order).
std::vector<RigScan> gate_rig_scans(const PipelineOptions& pipeline,
                                    std::span<const std::vector<Scan>> scans);

// The whole run: every output step of `scans` (time-ordered, from gate_rig_scans) through one
// DetectionFusion (windows of its options' width), then the smoother.
std::vector<BodyEstimate> fuse_detections(DetectionFusion& fusion, std::span<const RigScan> scans);

}  // namespace rave::motion
