// rave estimate: one velocity per scan of a sequence.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/eval/oracle.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::cli {

namespace {
constexpr const char* kEstimateUsage =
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
    "  --oracle-out FILE  write the oracle (LS on the truly static detections, needs labels:\n"
    "                     synthetic: sequences) as estimates, what rave eval --oracle reads\n"
    "  --quiet            no summary on stderr\n"
    "With --rig RIG.toml instead of --scans: the vehicle's motion from all its radars\n"
    "(rave estimate --rig x --help).\n";

// --inliers: stamp,detection,inlier[,label] per detection, the header chosen by the first scan.
class InlierWriter {
 public:
  explicit InlierWriter(const std::string& path) : out_(path) {}

  void write(const Scan& scan, const ScanEstimate& e) {
    if (!header_written_) {
      out_.write(scan.has_labels() ? "stamp,detection,inlier,label\n" : "stamp,detection,inlier\n");
      header_written_ = true;
    }
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f", scan.stamp);
    text_.clear();
    for (std::size_t i = 0; i < scan.size(); ++i) {
      text_ += stamp;
      text_ += ',' + std::to_string(i) + ',' + (e.inlier_mask[i] ? '1' : '0');
      if (scan.has_labels()) text_ += ',' + std::to_string(static_cast<int>(scan.label[i]));
      text_ += '\n';
    }
    out_.write(text_);
  }

  void commit() {
    if (!header_written_) out_.write("stamp,detection,inlier\n");
    out_.commit();
  }

 private:
  io::AtomicFile out_;
  std::string text_;
  bool header_written_ = false;
};

io::SourceOptions source_options(const Args& args) {
  io::SourceOptions options;
  options.skip_bad_rows = args.flag("--skip-bad-rows");
  options.topic = args.value("--topic");
  options.fields = args.value("--fields");
  options.truth_topic = args.value("--truth-topic");
  return options;
}

// --truth-out: written before the scans are read, committed with the estimates.
void open_truth_file(const Args& args, const io::ScanSource& source, const std::string& scans_path,
                     std::optional<io::AtomicFile>& out) {
  if (!args.has("--truth-out")) return;
  if (source.truth() == nullptr) {
    throw InputError(scans_path +
                     ": --truth-out: expected ground truth (a truth file beside the "
                     "scans, or a bag's truth topic), found none");
  }
  out.emplace(args.value("--truth-out"));
  out->write(io::format_truth_csv(*source.truth()));
}

// --oracle-out: least squares on the truly static detections, which needs the scans' labels.
void write_oracle(const Scan& scan, const std::string& scans_path, io::AtomicFile& out) {
  if (!scan.has_labels()) {
    throw InputError(scans_path +
                     ": --oracle-out: expected static/moving labels in the scans "
                     "(synthetic: sequences have them), found none");
  }
  out.write(io::format_estimate(oracle_estimate(scan), {}));
}

// Why scans failed, most common first: without --stats the reason is in no file, and a run
// where every scan fails on one cause (weights = "snr" on data without SNR) looked like a bad
// estimator.
void print_failures(const std::map<std::string, std::size_t>& failures) {
  std::vector<std::pair<std::size_t, std::string>> by_count;
  for (const auto& [reason, count] : failures) by_count.emplace_back(count, reason);
  std::stable_sort(by_count.begin(), by_count.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  constexpr std::size_t kShown = 3;
  for (std::size_t k = 0; k < by_count.size() && k < kShown; ++k) {
    std::fprintf(stderr, "rave estimate: %zu failed: %s\n", by_count[k].first,
                 by_count[k].second.c_str());
  }
  if (by_count.size() > kShown) {
    std::fprintf(stderr, "rave estimate: %zu more reasons (--stats: the failure column)\n",
                 by_count.size() - kShown);
  }
}

void print_summary(const SequenceRun& run, const io::ScanSource& source, double seconds,
                   const std::string& out_path,
                   const std::map<std::string, std::size_t>& failures) {
  for (const std::string& note : source.notes()) {
    std::fprintf(stderr, "rave estimate: %s\n", note.c_str());
  }
  const EvalSummary& s = run.score;
  std::fprintf(stderr,
               "rave estimate: %zu scans, %zu detections in %.3f s: %zu ok, %zu zero_velocity, "
               "%zu rejected, %zu failed -> %s\n",
               run.scans, run.detections, seconds, s.ok, s.zero_velocity, s.rejected, s.failed,
               out_path.c_str());
  print_failures(failures);
  if (run.dropped_scans > 0) {
    std::fprintf(stderr, "rave estimate: %zu scans dropped for a stamp not after the last one\n",
                 run.dropped_scans);
  }
}

}  // namespace

int run_estimate(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (std::string_view(argv[i]) == "--rig") return run_rig_estimate(argc, argv);
  const Args args(argc, argv, 2,
                  {"--config", "--scans", "--out", "--inliers", "--topic", "--fields",
                   "--truth-topic", "--truth-out", "--oracle-out"},
                  {"--stats", "--skip-bad-rows", "--quiet"});
  if (args.print_help(kEstimateUsage)) return 0;
  args.refuse_positional();
  const auto start = std::chrono::steady_clock::now();
  const Config config = load_config(args.require("--config"));
  const std::string scans_path = args.require("--scans");
  const std::string out_path = args.require("--out");

  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(&config));
  Pipeline pipeline(config, registry);
  const auto source = io::open_source(scans_path, source_options(args));
  std::optional<io::AtomicFile> truth_out;
  open_truth_file(args, *source, scans_path, truth_out);

  const io::EstimateColumns columns{args.flag("--stats")};
  io::AtomicFile out(out_path);
  out.write(io::estimates_header(columns));
  std::optional<InlierWriter> inliers;
  if (args.has("--inliers")) inliers.emplace(args.value("--inliers"));
  std::optional<io::AtomicFile> oracle_out;
  if (args.has("--oracle-out")) {
    oracle_out.emplace(args.value("--oracle-out"));
    oracle_out->write(io::estimates_header({}));
  }
  std::map<std::string, std::size_t> failures;  // reason -> scans
  const SequenceRun run =
      run_sequence(pipeline, *source, [&](const Scan& scan, const ScanEstimate& e) {
        out.write(io::format_estimate(e, columns));
        if (e.status == EstimateStatus::failed) ++failures[e.failure];
        if (inliers) inliers->write(scan, e);
        if (oracle_out) write_oracle(scan, scans_path, *oracle_out);
      });
  out.commit();
  if (truth_out) truth_out->commit();
  if (oracle_out) oracle_out->commit();
  if (inliers) inliers->commit();
  const double seconds = seconds_since(start);
  if (!args.flag("--quiet")) print_summary(run, *source, seconds, out_path, failures);
  return 0;
}

}  // namespace rave::cli
