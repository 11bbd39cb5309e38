// rave experiment: pipelines x sequences, scored, tabulated in the paper's layout.
//
// A shim over rave/experiment/: the schema reads the file, the runner runs every (pipeline,
// sequence) cell on a thread pool, the reports write the tables. Here: the arguments, the output
// folder, the progress line and the messages.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "rave/error.hpp"
#include "rave/experiment/reports.hpp"
#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::cli {

namespace {

namespace ex = rave::experiment;

constexpr const char* kUsage =
    "usage: rave experiment FILE.toml --out DIR [--threads N] [--plots]\n"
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
    "\n"
    "  --out DIR      output folder (created)\n"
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
    "  [experiment]  threads = 2\n"
    "  [[pipeline]]  name = \"ransac_ls\", config = \"pipelines/ransac_ls.toml\",\n"
    "                optional filter = true|false, zero_velocity = true|false, label = \"...\"\n"
    "  [[sequence]]  name = \"radar3\", path = \"...\" (a .csv, folder, .bag, .bin or\n"
    "                synthetic:NAME), optional truth, topic, fields, truth_topic,\n"
    "                radar_translation = [x, y, z], radar_rpy_deg = [roll, pitch, yaw]\n"
    "  [[sweep]]     name, config, mode = \"grid\"|\"zip\", [sweep.values] key = [values...]:\n"
    "                one pipeline per combination (docs/experiments.md)\n"
    "  seeds = N, baseline, catastrophic_bound ([experiment]; seeds also per pipeline): runs\n"
    "                per seed, intervals and the baseline comparison (statistics.csv)\n"
    "  [[table]]     name, title, pipelines = [...], sequences = [...] (default: all)\n"
    "  [plots]       pipelines = [...] drawn against the truth over time\n";

struct Options {
  std::filesystem::path file, out_dir;
  std::optional<int> threads;
  bool plots = false;
  std::optional<ex::SequenceSpec> one_sequence;  // --scans
};

int parse_threads(const std::string& text) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || n < 1 || n > 256) {
    throw UsageError("--threads: expected 1 to 256, found '" + text + "'");
  }
  return static_cast<int>(n);
}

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

Options parse_options(const Args& args) {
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
  if (args.has("--threads")) o.threads = parse_threads(args.value("--threads"));
  o.plots = args.flag("--plots");
  return o;
}

void create_output_folders(const std::filesystem::path& out_dir) {
  std::error_code error;
  std::filesystem::create_directories(out_dir / "estimates", error);
  std::filesystem::create_directories(out_dir / "truth", error);
  if (error) {
    throw InputError(out_dir.string() + ": cannot create the output folder: " + error.message());
  }
}

// Reads every sequence (in parallel), reports the readers' notes and writes each truth file.
std::vector<ex::LoadedSequence> load_sequences(const ex::Experiment& experiment, int threads,
                                               const std::filesystem::path& out_dir) {
  std::vector<ex::LoadedSequence> loaded(experiment.sequences.size());
  ex::parallel_for(loaded.size(), threads,
                   [&](std::size_t i) { loaded[i] = ex::load_sequence(experiment.sequences[i]); });
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    const char* name = experiment.sequences[i].name.c_str();
    for (const std::string& note : loaded[i].notes) {
      std::fprintf(stderr, "rave experiment: %s: %s\n", name, note.c_str());
    }
    if (!loaded[i].has_truth) {
      std::fprintf(stderr, "rave experiment: %s: no ground truth; only timing is reported\n", name);
      continue;
    }
    ex::write_file(out_dir / "truth" / (ex::file_name(experiment.sequences[i].name) + ".csv"),
                   io::format_truth_csv(loaded[i].truth));
  }
  return loaded;
}

}  // namespace

int run_experiment(int argc, char** argv) {
  const Args args(argc, argv, 2,
                  {"--out", "--threads", "--scans", "--name", "--topic", "--fields", "--truth",
                   "--truth-topic", "--data-root"},
                  {"--plots"});
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const Options o = parse_options(args);
  const auto start = std::chrono::steady_clock::now();
  const auto sequences = o.one_sequence ? ex::Sequences::optional : ex::Sequences::required;
  ex::Experiment experiment = ex::load_experiment(o.file, sequences, args.value("--data-root"));
  if (o.one_sequence) ex::use_only_sequence(experiment, *o.one_sequence);
  const int threads = o.threads.value_or(experiment.threads);
  create_output_folders(o.out_dir);

  PluginRegistry registry;
  ex::load_plugins(experiment, registry);
  // Fail on a bad pipeline before loading any data.
  ex::check_pipelines(experiment, registry);
  const auto loaded = load_sequences(experiment, threads, o.out_dir);

  const bool tty = isatty(fileno(stderr)) != 0;
  const auto cells = ex::cells_of(experiment);
  const auto on_done = [&](ex::CellResult& r, std::size_t done, std::size_t total) {
    ex::write_file(o.out_dir / r.estimates_file, r.estimates_csv);
    r.estimates_csv = {};  // written: do not hold every cell's estimates until the end
    std::fprintf(
        stderr, "%srave experiment: [%zu/%zu] %.1f s  %s x %s%s", tty ? "\r\033[K" : "", done,
        total, seconds_since(start), experiment.pipelines[r.cell.pipeline].name.c_str(),
        experiment.sequences[r.cell.sequence].name.c_str(), tty && done < total ? "" : "\n");
  };
  const auto results = ex::run_cells(cells, experiment, loaded, registry, threads, on_done);

  std::vector<bool> has_truth;
  for (const auto& s : loaded) has_truth.push_back(s.has_truth);
  const double wall = seconds_since(start);
  ex::write_reports(o.out_dir, {experiment, results, has_truth, wall, threads});
  std::fprintf(stderr, "rave experiment: %zu runs in %.1f s -> %s/results.{csv,json,md}\n",
               results.size(), wall, o.out_dir.c_str());
  if (o.plots) ex::plot_experiment(o.out_dir, experiment.file);
  return 0;
}

}  // namespace rave::cli
