// rave estimate --rig: the vehicle's motion from all the radars of a rig (rave estimate
// dispatches here when --rig is given).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/rig_estimator.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "rave/scan.hpp"

namespace rave::cli {

namespace {
constexpr const char* kRigEstimateUsage =
    "usage: rave estimate --config FILE --rig RIG.toml --out BODY.csv [options]\n"
    "\n"
    "Estimates the car's motion at its origin from every radar of the rig (radars.toml: one\n"
    "[[radar]] per radar with name, folder, x, y, z, yaw[, roll, pitch]), one row per distinct\n"
    "scan stamp:\n"
    "  stamp,vx,vy,vz,wx,wy,wz,status,radars,measurements,cov_vx_vx,...,cov_wz_wz\n"
    "(docs/vehicle-motion.md). The output appears only when the run succeeds.\n"
    "\n"
    "  --config FILE      pipeline configuration (TOML) for every radar\n"
    "  --rig FILE         the rig: radars and their mountings\n"
    "  --out FILE         the body-motion CSV to write\n"
    "  --fusion METHOD    detections (default: every radar's detections within +-40 ms of a\n"
    "                     step in one robust problem for (vx, vy, wz), the config's rejector and\n"
    "                     solver on a linear model, then a Kalman filter + smoother), filter\n"
    "                     (Kalman filter + smoother over each radar's pipeline estimates) or\n"
    "                     naive (least squares over the radar estimates within +-40 ms)\n"
    "  --no-smoother      detections, filter: causal (no Rauch-Tung-Striebel pass)\n"
    "  --window SECONDS   detections, naive: half-width of a step's window (default 0.04)\n"
    "  --constant-motion  detections: take every scan of a window as if at the step's time\n"
    "                     (default: its rows propagated there with the motion model's rate)\n"
    "  --calibrate-yaw    estimate each radar's mounting yaw error first, from the radars' own\n"
    "                     estimates and the no-slip condition (no ground truth), print it and\n"
    "                     fuse with the corrected rig\n"
    "  --track-angle-sigma DEG\n"
    "                     calibrate-yaw: prior sd of the car's own track angle, which shares the\n"
    "                     radars' common error out (default 0.25; 0: no slip exactly; inf: keep\n"
    "                     the configured common yaw; docs/vehicle-motion.md)\n"
    "  --identify-noise   filter: identify the filter's measurement and process noise from the\n"
    "                     drive itself first (maximum likelihood of the radars' estimates, no\n"
    "                     ground truth), print it and fuse with it\n"
    "  --gyro FILE        detections, filter: the vehicle's gyro (stamp,gyro_z[,...]) also\n"
    "                     measures the yaw rate at every step (sd 0.005 rad/s)\n"
    "  --no-heading-aid   keep the fused yaw rate as it is (default on a planar rig: corrected\n"
    "                     by the heading changes of the registered static detections)\n"
    "  --skip-bad-rows    drop bad detections instead of stopping\n"
    "  --quiet            no summary on stderr\n";

// Refuses a gyro that does not span the rig's scans (the output steps are their stamps), before
// any radar is estimated.
void check_gyro_covers_scans(std::span<const motion::GyroSample> gyro,
                             const motion::RigScans& scans, const std::string& gyro_file) {
  double first = std::numeric_limits<double>::infinity(), last = -first;
  for (const std::vector<Scan>& radar : scans.scans) {
    if (radar.empty()) continue;
    first = std::min(first, radar.front().stamp);
    last = std::max(last, radar.back().stamp);
  }
  if (first <= last) motion::check_gyro_span(gyro, first, last, gyro_file);
}

}  // namespace

int run_rig_estimate(int argc, char** argv) {
  const Args args(
      argc, argv, 2,
      {"--config", "--rig", "--out", "--fusion", "--window", "--track-angle-sigma", "--gyro"},
      {"--no-smoother", "--constant-motion", "--calibrate-yaw", "--identify-noise",
       "--no-heading-aid", "--skip-bad-rows", "--quiet"});
  if (args.print_help(kRigEstimateUsage)) return 0;
  args.refuse_positional();
  const auto start = std::chrono::steady_clock::now();
  const Config config = load_config(args.require("--config"));
  const Rig rig = load_rig(args.require("--rig"));
  const std::string out_path = args.require("--out");
  motion::RigEstimateOptions options;
  options.fusion = motion::parse_fusion_method(args.value("--fusion", "detections"), "--fusion");
  options.filter.motion_model.smooth = !args.flag("--no-smoother");
  options.detections.motion_model.smooth = options.filter.motion_model.smooth;
  options.detections.propagate = !args.flag("--constant-motion");
  options.calibrate_yaw = args.flag("--calibrate-yaw");
  options.heading_aid = !args.flag("--no-heading-aid");
  options.identify_noise = args.flag("--identify-noise");
  if (options.identify_noise && options.fusion != motion::FusionMethod::filter) {
    throw UsageError(std::string("--identify-noise: the filter fusion only, found --fusion ") +
                     motion::fusion_method_name(options.fusion));
  }
  if (args.has("--track-angle-sigma")) {  // degrees (inf allowed), kept in radians
    options.calibration.track_angle_sigma =
        args.number<double>("--track-angle-sigma", "", "degrees >= 0 (or inf)",
                            [](double sigma) { return sigma >= 0.0; }) *
        std::numbers::pi / 180.0;
  }
  if (args.has("--window")) {
    options.detections.window = options.naive.window = args.number<double>(
        "--window", "", "seconds >= 0", [](double w) { return std::isfinite(w) && w >= 0.0; });
  }

  std::vector<motion::GyroSample> gyro;
  if (args.has("--gyro")) {
    if (!motion::takes_gyro(options.fusion)) {
      throw UsageError("--gyro: the naive fusion takes no gyro (detections and filter do)");
    }
    gyro = motion::read_gyro_csv(args.value("--gyro"));
    options.gyro.samples = gyro;
  }

  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(&config));
  io::SourceOptions source_options;
  source_options.skip_bad_rows = args.flag("--skip-bad-rows");
  const motion::RigScans scans = motion::read_rig_scans(rig, source_options);
  if (!gyro.empty()) check_gyro_covers_scans(gyro, scans, args.value("--gyro"));
  motion::RigEstimateReport report;
  const auto body = motion::estimate_rig(config, registry, rig, scans, options, &report);
  motion::write_body_csv(out_path, body);

  if (!args.flag("--quiet")) {
    if (options.calibrate_yaw) {
      for (const motion::MountingYawError& e : report.calibration.radars)
        std::fprintf(stderr, "rave estimate: %s: %s\n", e.radar.c_str(), describe(e).c_str());
      std::fprintf(stderr, "rave estimate: %s\n", describe(report.calibration).c_str());
    }
    if (report.noise) std::fprintf(stderr, "rave estimate: %s\n", describe(*report.noise).c_str());
    if (report.heading_aided) {
      std::fprintf(stderr, "rave estimate: heading aid: %zu registered heading changes\n",
                   report.heading_changes.size());
    }
    std::size_t counts[3] = {0, 0, 0};
    for (const motion::BodyEstimate& e : body) ++counts[static_cast<int>(e.status)];
    const double seconds = seconds_since(start);
    for (const std::string& note : scans.notes)
      std::fprintf(stderr, "rave estimate: %s\n", note.c_str());
    std::fprintf(
        stderr,
        "rave estimate: %zu radars, %zu steps in %.3f s: %zu ok, %zu predicted, %zu failed -> %s\n",
        rig.radars.size(), body.size(), seconds, counts[0], counts[1], counts[2], out_path.c_str());
  }
  return 0;
}

}  // namespace rave::cli
