// rave experiment: pipelines x sequences, scored, tabulated in the paper's layout.
//
// A shim over rave/experiment/: the schema reads the file, execute() runs the shard's cells into
// the output folder (threads or child processes, resume), the reports write the tables. Here: the
// arguments and the last message. `rave experiment merge` is experiment_merge.cpp.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "rave/error.hpp"
#include "rave/experiment/execute.hpp"
#include "rave/experiment/odometry.hpp"
#include "rave/experiment/reports.hpp"
#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/experiment/shard.hpp"
#include "rave/io/atomic_file.hpp"

namespace rave::cli {

namespace {

namespace ex = rave::experiment;

constexpr const char* kExperimentUsage =
    "usage: rave experiment FILE.toml --out DIR [--threads N] [--plots] [--shard I/N] [--resume]\n"
    "                       [--scans PATH [--name N] [--topic T] [--fields PRESET]\n"
    "                        [--truth FILE | --truth-topic T]]\n"
    "\n"
    "Runs every pipeline of the experiment on every sequence and writes under DIR:\n"
    "  results.csv, results.json   one row / object per pipeline x sequence run\n"
    "  results.md                  per table: per-axis RMSE (rows = pipelines, columns =\n"
    "                              sequences, best per column and axis in bold), then per run\n"
    "                              coverage, MAE, median and p95 time per scan, inlier\n"
    "                              precision / recall (where the data has labels)\n"
    "  estimates/<pipeline>__<sequence>.csv   each run's estimates (rave estimate's format)\n"
    "  truth/<sequence>.csv        each sequence's ground truth in the radar frame\n"
    "  odometry.md, odometry.csv   with [[rig]]s: per rig, each pipeline's vehicle motion (each\n"
    "                              fusion, + gyro, each radar alone) dead-reckoned and scored\n"
    "                              against the truth: ATE, t_rel / r_rel over 10-100 m, drift\n"
    "  odometry/                   their trajectories (.tum) and fused body motion (.body.csv)\n"
    "\n"
    "  --out DIR      output folder (created); also holds shard.toml and cells/<cell>.toml,\n"
    "                 one record per finished cell with the hash of its inputs\n"
    "  --shard I/N    run only shard I of N (1 <= I <= N): the cells ordered by sequence name,\n"
    "                 then pipeline name, cut into N near-equal runs; then\n"
    "                 rave experiment merge DIR... --out DIR (see rave experiment merge --help)\n"
    "  --isolate      run each cell in a child process (as isolate = true in the file)\n"
    "  --resume       keep the cells of an earlier run into DIR whose record is ok and whose\n"
    "                 input hash (config, plugins, data, rave build) matches; run the others\n"
    "  --threads N    worker threads (default: [experiment] threads, else 2)\n"
    "  --plots        then draw the figures with tools/plot_experiment.py (python3-matplotlib;\n"
    "                 interpreter: $RAVE_PYTHON, else /usr/bin/python3, else python3)\n"
    "  --data-root DIR  replaces {data_root} in the file's sequence paths and patterns\n"
    "                 (default: [experiment] data_root, relative to the file)\n"
    "  --scans PATH   run on this one sequence instead of the file's [[sequence]] tables (every\n"
    "                 table then has this one column), e.g. a bag of the IRS or ColoRadar data\n"
    "                 set: rave experiment configs/experiments/methods.toml --scans run.bag\n"
    "                 --fields irs --out DIR\n"
    "  --name N       its column name (default: the file name without extension)\n"
    "  --topic T, --fields PRESET, --truth FILE, --truth-topic T (or none)\n"
    "                 as the sequence keys topic, fields, truth, truth_topic below; a bag's\n"
    "                 only twist/odometry/pose topic is its truth unless told otherwise\n"
    "\n"
    "Experiment file (paths relative to it):\n"
    "  [experiment]  threads = 2, isolate = false (true: each cell in a child process, so a\n"
    "                plugin that crashes marks its cell crashed; always for plugins from\n"
    "                outside rave's own plugin folder), cell_timeout_s = 0 (> 0: a cell's time\n"
    "                limit, past it the cell is timeout; implies isolate)\n"
    "  [[pipeline]]  name = \"ransac_ls\", config = \"pipelines/ransac_ls.toml\",\n"
    "                optional filter = true|false, zero_velocity = true|false, label = \"...\"\n"
    "  [[sequence]]  name = \"radar3\", path = \"...\" (a .csv, folder, .bag, .bin or\n"
    "                synthetic:NAME), optional truth, topic, fields, truth_topic,\n"
    "                radar_translation = [x, y, z], radar_rpy_deg = [roll, pitch, yaw]\n"
    "  [[table]]     name, title, pipelines = [...], sequences = [...] (default: all)\n"
    "  [plots]       pipelines = [...] drawn against the truth over time\n"
    "  [[rig]]       name, path = \"radars.toml\", truth = \"vehicle.csv\", optional gyro =\n"
    "                \"imu.csv\" (then no [[sequence]] is needed; not with --shard)\n"
    "  [odometry]    pipelines = [...] (default: all), fusion = \"detections\" | \"naive\" |\n"
    "                \"filter\" or a list of them, single_radars = true, calibrate_yaw = false\n"
    "                (each fusion again with the mounting yaws estimated first), unaided =\n"
    "                false (each fusion again without the heading aid), identify_noise =\n"
    "                false (each filter fusion again with its noise identified first),\n"
    "                truth_yaw = false\n"
    "                (each fused row and each radar alone again with the truth's yaw rate,\n"
    "                an oracle)\n";

struct Options {
  std::filesystem::path file, out_dir;
  std::optional<int> threads;
  bool plots = false;
  std::optional<ex::SequenceSpec> one_sequence;  // --scans
  ex::Shard shard;
  bool resume = false;
  bool isolate = false;
};

ex::SequenceSpec sequence_of_arguments(const Args& args) {
  if (args.has("--truth") && args.has("--truth-topic")) {
    throw UsageError("--truth and --truth-topic: expected one source of ground truth, found both");
  }
  ex::SequenceSpec s;
  s.path = args.value("--scans");
  s.name = args.has("--name") ? args.value("--name") : s.path.stem().string();
  if (s.name.empty()) s.name = s.path.filename().string();  // e.g. synthetic:NAME
  s.options.topic = args.value("--topic");
  s.options.fields = args.value("--fields");
  s.options.truth = args.value("--truth");
  s.options.truth_topic = args.value("--truth-topic");
  return s;
}

Options parse_experiment_options(const Args& args) {
  if (args.positional().size() != 1) throw UsageError("expected one experiment file");
  Options o;
  o.file = args.positional()[0];
  for (const char* option : {"--name", "--topic", "--fields", "--truth", "--truth-topic"}) {
    if (args.has(option) && !args.has("--scans")) {
      throw UsageError(std::string(option) +
                       " describes the sequence of --scans, which is missing");
    }
  }
  if (args.has("--scans")) o.one_sequence = sequence_of_arguments(args);
  o.out_dir = args.require("--out");
  if (args.has("--threads")) {
    o.threads =
        args.number<int>("--threads", "", "1 to 256", [](int n) { return n >= 1 && n <= 256; });
  }
  o.plots = args.flag("--plots");
  o.resume = args.flag("--resume");
  o.isolate = args.flag("--isolate");
  if (args.has("--shard")) {
    try {
      o.shard = ex::parse_shard(args.value("--shard"), "--shard");
    } catch (const InputError& e) {
      throw UsageError(e.what());
    }
  }
  return o;
}

// The experiment as given, for a later merge: paths as typed, with the folder they are relative to.
ex::ExperimentSource source_of(const Options& o, const Args& args) {
  ex::ExperimentSource source;
  source.file = o.file;
  source.working_dir = std::filesystem::absolute(std::filesystem::current_path());
  source.data_root = args.value("--data-root");
  source.one_sequence = o.one_sequence;
  return source;
}

// The cells (pipelines x sequences) into the output folder, then results.{csv,json,md}.
void run_cells(const ex::Experiment& experiment, const PluginRegistry& registry, const Options& o,
               const ex::ExperimentSource& source) {
  const auto start = std::chrono::steady_clock::now();
  ex::ExecuteOptions run;
  run.out_dir = o.out_dir;
  run.source = source;
  run.shard = o.shard;
  run.resume = o.resume;
  run.threads = o.threads.value_or(experiment.threads);
  run.terminal = isatty(fileno(stderr)) != 0;
  const ex::ExecuteResult result = ex::execute(experiment, registry, run);
  const double wall = seconds_since(start);
  ex::write_reports(o.out_dir,
                    {experiment, result.cells, result.sequence_has_truth, wall, run.threads});
  std::fprintf(stderr, "rave experiment: %zu runs in %.1f s -> %s/results.{csv,json,md}\n",
               result.cells.size(), wall, o.out_dir.c_str());
}

// The odometry table of the file's [[rig]]s, after the cells (rave/experiment/odometry.hpp).
void run_odometry_table(const ex::Experiment& experiment, const PluginRegistry& registry,
                        const std::filesystem::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const ex::OdometryResult odometry = ex::run_odometry(experiment, registry);
  ex::write_odometry(out_dir, experiment, odometry);
  for (const std::string& note : odometry.notes) {
    std::fprintf(stderr, "rave experiment: %s\n", note.c_str());
  }
  std::fprintf(stderr,
               "rave experiment: %zu odometry runs on %zu rigs in %.1f s -> %s/odometry.md\n",
               odometry.runs.size(), experiment.rigs.size(), seconds_since(start), out_dir.c_str());
}

}  // namespace

int run_experiment(int argc, char** argv) {
  if (argc > 2 && std::string(argv[2]) == "merge") return run_experiment_merge(argc, argv);
  const Args args(argc, argv, 2,
                  {"--out", "--threads", "--scans", "--name", "--topic", "--fields", "--truth",
                   "--truth-topic", "--data-root", "--shard"},
                  {"--plots", "--resume", "--isolate"});
  if (args.help()) {
    std::fputs(kExperimentUsage, stdout);
    return 0;
  }
  const Options o = parse_experiment_options(args);
  const ex::ExperimentSource source = source_of(o, args);
  ex::Experiment experiment = source.load();
  experiment.isolate = experiment.isolate || o.isolate;
  if (!experiment.rigs.empty() && o.shard.count > 1) {
    throw UsageError("--shard " + o.shard.text() + ": " + o.file.string() +
                     " has [[rig]]s, whose odometry table is not sharded: run it without --shard");
  }
  PluginRegistry registry;
  ex::load_plugins(experiment, registry);
  io::make_output_folder(o.out_dir);  // before any run: `--out FILE` fails here, not at the end
  // An experiment of rigs alone has no cells and writes no results.*.
  if (!experiment.sequences.empty()) run_cells(experiment, registry, o, source);
  if (!experiment.rigs.empty()) run_odometry_table(experiment, registry, o.out_dir);
  if (o.plots) ex::plot_experiment(o.out_dir, experiment.file);
  return 0;
}

}  // namespace rave::cli
