// rave/motion/rig_estimator.hpp - a whole rig, from its radars' scans to the body motion.
//
//   detections (default): all radars' gated detections -> one robust problem per output step
//       (the configured rejector + solver on a linear model, detection_fusion.hpp) -> BodyEstimate
//   naive, filter: per radar: scans -> Pipeline (the configured rejector + solver) ->
//       RadarVelocity; all radars: merge_in_time -> fuse (fusion.hpp) -> BodyEstimate per step
//   then, for every fusion of a planar rig (unless heading_aid is off): the yaw rate corrected by
//       the heading changes of the registered static detections (heading_aid.hpp)
//
// estimate_rig() is the one place the fusion is chosen.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rave/config.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/motion/detection_fusion.hpp"
#include "rave/motion/fusion.hpp"
#include "rave/motion/heading_aid.hpp"
#include "rave/motion/mounting_calibration.hpp"
#include "rave/rig.hpp"

namespace rave::motion {

enum class FusionMethod { detections, naive, filter };
inline constexpr const char* kFusionMethods = "detections, naive or filter";

// The method's name, as --fusion and [odometry] fusion spell it; nullopt for any other text.
std::optional<FusionMethod> fusion_method_named(std::string_view name);
const char* fusion_method_name(FusionMethod method);
// fusion_method_named(text); throws InputError naming `where` otherwise.
FusionMethod parse_fusion_method(const std::string& text, const std::string& where);
// Whether the method measures a gyro (RigEstimateOptions::gyro): the detection and filter fusions
// do in their Kalman filters; the naive fusion has none and refuses it.
constexpr bool takes_gyro(FusionMethod method) { return method != FusionMethod::naive; }

struct RigEstimateOptions {
  FusionMethod fusion = FusionMethod::detections;
  DetectionFusionOptions detections;
  NaiveFusionOptions naive;
  FilterFusionOptions filter;
  // The filter fusion's noise identified from the radars' estimates of this drive first
  // (identify_filter_noise in fusion.hpp), starting from `filter`; every fusion of the run (the
  // calibration's too) identifies its own. The filter fusion only: the others refuse it
  // (std::invalid_argument).
  bool identify_noise = false;
  // Estimate each radar's mounting yaw error first (mounting_calibration.hpp: from the radars'
  // own pipeline estimates and the yaw rate of this fusion on the configured rig) and fuse
  // again with the corrected rig.
  bool calibrate_yaw = false;
  MountingYawOptions calibration;
  // Correct the fused yaw rate by registering the static detections (heading_aid.hpp); a rig
  // that is not planar (rig_axes) is left as fused.
  bool heading_aid = true;
  HeadingAidOptions heading;
  // The vehicle's gyro (rave estimate --gyro; its samples are not owned): the detection and filter
  // fusions measure wz with it at every step, the naive fusion refuses it (std::invalid_argument).
  GyroMeasurement gyro;
};

// Every radar's scans, radar by radar in rig order (scans[r] belongs to rig.radars[r]), their
// stamps on the car's clock (each radar's time_offset added, rave/rig.hpp).
struct RigScans {
  std::vector<std::vector<Scan>> scans;
  std::vector<std::string> notes;  // the readers' notes, prefixed with the radar's name
};

RigScans read_rig_scans(const Rig& rig, const io::SourceOptions& options = {});

// Each radar's scans through its own Pipeline (same config, fresh filter and warm start per
// radar): estimates[r][k] is scan k of radar r.
std::vector<std::vector<ScanEstimate>> estimate_radars(const Config& config,
                                                       const PluginRegistry& registry,
                                                       const RigScans& scans);

// The naive or the filter fusion of the radars' estimates; with options.identify_noise the
// filter's noise is identified first and, when `identified` is given, stored there.
std::vector<BodyEstimate> fuse_rig(const Rig& rig,
                                   const std::vector<std::vector<ScanEstimate>>& estimates,
                                   const RigEstimateOptions& options,
                                   FilterNoiseIdentification* identified = nullptr);

// What estimate_rig found on the way, for the caller to report.
struct RigEstimateReport {
  MountingYawCalibration calibration;  // with options.calibrate_yaw
  // With options.identify_noise: the noise the final fusion used (after the calibration's).
  std::optional<FilterNoiseIdentification> noise;
  std::vector<HeadingChange> heading_changes;  // with options.heading_aid on a planar rig
  bool heading_aided = false;                  // the aid ran (a planar rig)
};

// The whole rig with the chosen fusion: the body motion at every output step. `report` (when
// given) receives what the calibration and the heading aid found.
std::vector<BodyEstimate> estimate_rig(const Config& config, const PluginRegistry& registry,
                                       const Rig& rig, const RigScans& scans,
                                       const RigEstimateOptions& options,
                                       RigEstimateReport* report = nullptr);

}  // namespace rave::motion
