// rave estimate --rig: the vehicle's motion from all the radars of a rig (rave estimate
// dispatches here when --rig is given).
#include <chrono>
#include <cstdio>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/rig_estimator.hpp"

namespace rave::cli {

namespace {
constexpr const char* kUsage =
    "usage: rave estimate --config FILE --rig RIG.toml --out BODY.csv [options]\n"
    "\n"
    "Runs the configured pipeline on every radar of the rig (radars.toml: one [[radar]] per\n"
    "radar with name, folder, x, y, z, yaw[, roll, pitch]) and fuses the per-scan radar\n"
    "velocities into the car's planar motion at its origin, one row per distinct scan stamp:\n"
    "  stamp,vx,vy,vz,wx,wy,wz,status,radars,measurements,cov_vx_vx,...,cov_wz_wz\n"
    "(docs/vehicle-motion.md). The output appears only when the run succeeds.\n"
    "\n"
    "  --config FILE      pipeline configuration (TOML) for every radar\n"
    "  --rig FILE         the rig: radars and their mountings\n"
    "  --out FILE         the body-motion CSV to write\n"
    "  --fusion METHOD    filter (default: Kalman filter + smoother over the radar estimates,\n"
    "                     weighted by their covariances) or naive (least squares over the\n"
    "                     estimates within +-40 ms of each step)\n"
    "  --no-smoother      filter only, causal (no Rauch-Tung-Striebel pass)\n"
    "  --skip-bad-rows    drop bad detections instead of stopping\n"
    "  --quiet            no summary on stderr\n";
}

int run_rig_estimate(int argc, char** argv) {
  const Args args(argc, argv, 2, {"--config", "--rig", "--out", "--fusion"},
                  {"--no-smoother", "--skip-bad-rows", "--quiet"});
  if (args.print_help(kUsage)) return 0;
  args.refuse_positional();
  const auto start = std::chrono::steady_clock::now();
  const Config config = load_config(args.require("--config"));
  const Rig rig = load_rig(args.require("--rig"));
  const std::string out_path = args.require("--out");
  motion::RigEstimateOptions options;
  options.fusion = motion::parse_fusion_method(args.value("--fusion", "filter"), "--fusion");
  options.filter.smooth = !args.flag("--no-smoother");

  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(&config));
  io::SourceOptions source_options;
  source_options.skip_bad_rows = args.flag("--skip-bad-rows");
  const motion::RigScans scans = motion::read_rig_scans(rig, source_options);
  const auto estimates = motion::estimate_radars(config, registry, scans);
  const auto body = motion::fuse_rig(rig, estimates, options);
  motion::write_body_csv(out_path, body);

  if (!args.flag("--quiet")) {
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
