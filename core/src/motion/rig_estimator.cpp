#include "rave/motion/rig_estimator.hpp"

#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>

#include "rave/error.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::motion {

std::optional<FusionMethod> fusion_method_named(std::string_view name) {
  for (FusionMethod m : {FusionMethod::detections, FusionMethod::naive, FusionMethod::filter}) {
    if (name == fusion_method_name(m)) return m;
  }
  return std::nullopt;
}

const char* fusion_method_name(FusionMethod method) {
  switch (method) {
    case FusionMethod::naive:
      return "naive";
    case FusionMethod::filter:
      return "filter";
    default:
      return "detections";
  }
}

FusionMethod parse_fusion_method(const std::string& text, const std::string& where) {
  if (const auto method = fusion_method_named(text)) return *method;
  throw InputError(where + ": expected " + kFusionMethods + ", found '" + text + "'");
}

RigScans read_rig_scans(const Rig& rig, const io::SourceOptions& options) {
  RigScans out;
  for (const RadarMount& mount : rig.radars) {
    std::error_code error;
    if (!std::filesystem::exists(mount.folder, error)) {
      throw InputError(rig.file.string() + ": radar '" + mount.name + "': expected its folder " +
                       mount.folder.string() + " (relative to the rig file), found none");
    }
    const auto source = io::open_source(mount.folder, options);
    std::vector<Scan>& radar = out.scans.emplace_back(io::read_all(*source));
    // From here on every stamp is the car's clock (rave/rig.hpp: time_offset).
    for (Scan& scan : radar) scan.stamp += mount.time_offset;
    for (const std::string& note : source->notes()) out.notes.push_back(mount.name + ": " + note);
  }
  return out;
}

std::vector<std::vector<ScanEstimate>> estimate_radars(const Config& config,
                                                       const PluginRegistry& registry,
                                                       const RigScans& scans) {
  std::vector<std::vector<ScanEstimate>> estimates;
  for (const std::vector<Scan>& radar : scans.scans) {
    // A fresh pipeline per radar: each radar's estimates are exactly what `rave estimate` gives.
    Pipeline pipeline(config, registry);
    std::vector<ScanEstimate>& out = estimates.emplace_back();
    out.reserve(radar.size());
    for (std::size_t k = 0; k < radar.size(); ++k) out.push_back(pipeline.process(radar[k], k));
  }
  return estimates;
}

namespace {

// What a fusion method does not take: std::invalid_argument naming it.
void check_fusion_options(const RigEstimateOptions& options) {
  if (!takes_gyro(options.fusion) && !options.gyro.samples.empty()) {
    throw std::invalid_argument("the naive fusion takes no gyro (detections and filter do)");
  }
  if (options.identify_noise && options.fusion != FusionMethod::filter) {
    throw std::invalid_argument(std::string("the noise identification serves the filter fusion "
                                            "only, found the ") +
                                fusion_method_name(options.fusion) + " fusion");
  }
}

}  // namespace

std::vector<BodyEstimate> fuse_rig(const Rig& rig,
                                   const std::vector<std::vector<ScanEstimate>>& estimates,
                                   const RigEstimateOptions& options,
                                   FilterNoiseIdentification* identified) {
  check_fusion_options(options);
  std::vector<std::vector<RadarVelocity>> per_radar(estimates.size());
  for (std::size_t r = 0; r < estimates.size(); ++r) {
    for (const ScanEstimate& e : estimates[r])
      per_radar[r].push_back(radar_velocity_from_estimate(e, r));
  }
  const std::vector<RadarVelocity> merged = merge_in_time(per_radar);
  switch (options.fusion) {
    case FusionMethod::naive:
      return fuse_naive(rig, merged, options.naive);
    default: {
      if (!options.identify_noise) return fuse_filter(rig, merged, options.filter, options.gyro);
      const FilterNoiseIdentification noise = identify_filter_noise(rig, merged, options.filter);
      if (identified != nullptr) *identified = noise;
      return fuse_filter(rig, merged, noise.options, options.gyro);
    }
  }
}

namespace {

std::vector<BodyEstimate> fuse_all_detections(const Config& config, const PluginRegistry& registry,
                                              const Rig& rig, BodyAxes axes,
                                              std::span<const RigScan> gated,
                                              const DetectionFusionOptions& options,
                                              const GyroMeasurement& gyro) {
  DetectionFusion fusion(config, registry, rig, axes, options);
  fusion.use_gyro(gyro);
  return fuse_detections(fusion, gated);
}

}  // namespace

std::vector<BodyEstimate> estimate_rig(const Config& config, const PluginRegistry& registry,
                                       const Rig& rig, const RigScans& scans,
                                       const RigEstimateOptions& options,
                                       RigEstimateReport* report) {
  check_fusion_options(options);
  RigEstimateReport local;
  RigEstimateReport& found = report != nullptr ? *report : local;
  found = {};
  // The radars' own estimates do not depend on their mountings: computed at most once, they
  // serve the naive and filter fusions and the calibration.
  std::optional<std::vector<std::vector<ScanEstimate>>> estimates;
  auto radar_estimates = [&]() -> const std::vector<std::vector<ScanEstimate>>& {
    if (!estimates) estimates = estimate_radars(config, registry, scans);
    return *estimates;
  };
  // The gated scans serve the detection fusion (once per fuse) and the heading aid: gated at
  // most once. The axes do not depend on the mounting yaws that the calibration corrects.
  std::optional<std::vector<RigScan>> gated;
  auto gated_scans = [&]() -> const std::vector<RigScan>& {
    if (!gated) gated = gate_rig_scans(config.pipeline, scans.scans);
    return *gated;
  };
  const BodyAxes axes = rig_axes(rig, scans.scans);
  auto fuse = [&](const Rig& mounted) {
    if (options.fusion == FusionMethod::detections) {
      return fuse_all_detections(config, registry, mounted, axes, gated_scans(), options.detections,
                                 options.gyro);
    }
    // Each fusion identifies its own noise; the report keeps the last, the final fusion's.
    FilterNoiseIdentification noise;
    std::vector<BodyEstimate> body = fuse_rig(mounted, radar_estimates(), options, &noise);
    if (options.identify_noise) found.noise = noise;
    return body;
  };
  // The calibration's yaw rate comes from the chosen fusion on the rig as configured.
  const Rig mounted =
      options.calibrate_yaw
          ? corrected_rig(rig, found.calibration = estimate_mounting_yaw(
                                   rig, radar_estimates(), fuse(rig), options.calibration))
          : rig;
  std::vector<BodyEstimate> body = fuse(mounted);
  if (!options.heading_aid || axes != BodyAxes::planar) return body;
  found.heading_aided = true;
  return aid_heading(mounted, gated_scans(), body, options.heading, &found.heading_changes);
}

}  // namespace rave::motion
