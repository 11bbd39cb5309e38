// rave estimate: one velocity per scan of a sequence.
#include <chrono>
#include <cstdio>
#include <optional>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::cli {

namespace {
constexpr const char* kUsage =
    "usage: rave estimate --config FILE --scans PATH --out FILE [options]\n"
    "\n"
    "Runs the configured pipeline (gate, zero-velocity, rejector, solver, feasibility filter)\n"
    "on every scan and writes one row per scan:\n"
    "  stamp,vx,vy,vz,status,points,inliers,sigma_vx,sigma_vy,sigma_vz,runtime_us\n"
    "The output appears only when the run succeeds (no half-written file).\n"
    "\n"
    "  --config FILE      pipeline configuration (TOML), e.g. configs/default.toml\n"
    "  --scans PATH       scans: a canonical .csv (or a folder holding scans.csv), a ROS 1\n"
    "                     .bag, a .bin file or folder (View-of-Delft), or synthetic:NAME\n"
    "  --out FILE         the estimates CSV to write\n"
    "  --stats            add each stage's statistics (iterations, score, termination,\n"
    "                     prior_used, failure reason) as extra columns\n"
    "  --inliers FILE     write per-detection inlier flags: stamp,detection,inlier[,label]\n"
    "  --skip-bad-rows    drop detections with a bad number, NaN/Inf or a stamp going\n"
    "                     backwards instead of stopping; the count is reported\n"
    "  --topic T          topic with the radar scans (bag files)\n"
    "  --fields PRESET    field mapping preset (bag files)\n"
    "  --truth-topic T    ground-truth topic of the bag (twist, odometry or pose; default:\n"
    "                     the bag's only such topic, 'none' for none)\n"
    "  --truth-out FILE   write the sequence's ground truth in the radar frame\n"
    "                     (stamp,vx,vy,vz, what rave eval --truth reads)\n"
    "  --quiet            no summary on stderr\n"
    "With --rig RIG.toml instead of --scans: the vehicle's motion from all its radars\n"
    "(rave estimate --rig x --help).\n";
}

int run_estimate(int argc, char** argv) {
  for (int i = 2; i < argc; ++i) if (std::string_view(argv[i]) == "--rig") return run_rig_estimate(argc, argv);
  const Args args(argc, argv, 2,
                  {"--config", "--scans", "--out", "--inliers", "--topic", "--fields",
                   "--truth-topic", "--truth-out"},
                  {"--stats", "--skip-bad-rows", "--quiet"});
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (!args.positional().empty()) throw UsageError("unexpected argument " + args.positional()[0]);
  const auto start = std::chrono::steady_clock::now();
  const Config config = load_config(args.require("--config"));
  const std::string scans_path = args.require("--scans");
  const std::string out_path = args.require("--out");

  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(&config));
  Pipeline pipeline(config, registry);

  io::SourceOptions source_options;
  source_options.skip_bad_rows = args.flag("--skip-bad-rows");
  source_options.topic = args.value("--topic");
  source_options.fields = args.value("--fields");
  source_options.truth_topic = args.value("--truth-topic");
  const auto source = io::open_source(scans_path, source_options);
  std::optional<io::AtomicFile> truth_out;
  if (args.has("--truth-out")) {
    if (source->truth() == nullptr) {
      throw InputError(scans_path + ": --truth-out: expected ground truth (a truth file beside the "
                       "scans, or a bag's truth topic), found none");
    }
    truth_out.emplace(args.value("--truth-out"));
    truth_out->write(io::format_truth_csv(*source->truth()));
  }

  const io::EstimateColumns columns{args.flag("--stats")};
  io::AtomicFile out(out_path);
  out.write(io::estimates_header(columns));
  std::optional<io::AtomicFile> inliers;
  if (args.has("--inliers")) {
    inliers.emplace(args.value("--inliers"));
  }
  std::size_t counts[4] = {0, 0, 0, 0};
  std::size_t scans = 0, detections = 0;
  Scan scan;
  std::string text;
  bool inliers_header = false;
  while (source->next(scan)) {
    const ScanEstimate e = pipeline.process(scan, scans);
    out.write(io::format_estimate(e, columns));
    ++counts[static_cast<int>(e.status)];
    ++scans;
    detections += scan.size();
    if (inliers) {
      if (!inliers_header) {
        inliers->write(scan.has_labels() ? "stamp,detection,inlier,label\n" : "stamp,detection,inlier\n");
        inliers_header = true;
      }
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%.6f", scan.stamp);
      text.clear();
      for (std::size_t i = 0; i < scan.size(); ++i) {
        text += stamp;
        text += ',' + std::to_string(i) + ',' + (e.inlier_mask[i] ? '1' : '0');
        if (scan.has_labels()) text += ',' + std::to_string(static_cast<int>(scan.label[i]));
        text += '\n';
      }
      inliers->write(text);
    }
  }
  out.commit();
  if (truth_out) truth_out->commit();
  if (inliers) {
    if (!inliers_header) inliers->write("stamp,detection,inlier\n");
    inliers->commit();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.flag("--quiet")) {
    for (const std::string& note : source->notes()) std::fprintf(stderr, "rave estimate: %s\n", note.c_str());
    std::fprintf(stderr,
                 "rave estimate: %zu scans, %zu detections in %.3f s: %zu ok, %zu zero_velocity, "
                 "%zu rejected, %zu failed -> %s\n",
                 scans, detections, seconds, counts[0], counts[1], counts[2], counts[3],
                 out_path.c_str());
  }
  return 0;
}

}  // namespace rave::cli
