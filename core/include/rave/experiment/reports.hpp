// rave/experiment/reports.hpp - the experiment's tables, made from a list of CellResults.
//
//   results.csv   one row per cell (what tools and merges read)
//   results.json  the experiment (pipelines, sequences, plots) and one object per cell
//   results.md    per table: per-axis RMSE (rows = pipelines, columns = sequences, best per
//                 column and axis in bold), then per cell coverage, MAE, median and p95 time per
//                 scan, inlier precision / recall
//   statistics.csv  with seeds, sweeps or a baseline (Experiment::statistics) only: per table,
//                   pipeline and sequence the intervals over seeds and scans, the comparison
//                   with the baseline and the catastrophic rates; results.md then shows them
//                   under each table, and results.csv / .json get the seed, the swept values,
//                   the RMSE of the error norm and the catastrophic rates per run
// Missing values follow rave/io/number_format.hpp: empty in CSV, null in JSON, n/a in Markdown.
// The writers are pure (text in, text out); write_reports() puts them under a folder
// atomically, and plot_experiment() runs tools/plot_experiment.py over that folder.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

struct ReportInput {
  const Experiment& experiment;
  std::span<const CellResult> cells;     // in (pipeline, sequence, seed index) order
  std::vector<bool> sequence_has_truth;  // per Experiment::sequences entry
  double wall_seconds = 0.0;
  int threads = 1;
};

std::string results_csv(const ReportInput& input);
std::string results_json(const ReportInput& input);
std::string results_markdown(const ReportInput& input);
// With Experiment::statistics: per table x pipeline x sequence, the intervals, the baseline
// comparison and the catastrophic rates (rave/experiment/statistics.hpp), one row each.
std::string results_statistics_csv(const ReportInput& input);

// Writes text to file through a temporary file renamed on success (no half-written output).
void write_file(const std::filesystem::path& file, const std::string& text);
// results.{csv,json,md} under `dir`.
void write_reports(const std::filesystem::path& dir, const ReportInput& input);

// tools/plot_experiment.py: $RAVE_PLOT_SCRIPT, beside a build tree (build/bin/rave -> tools/),
// in an install (bin/rave -> share/rave/tools/), relative to the experiment file
// (configs/experiments/), or in the source tree the build was configured from (a build tree
// outside it); empty when none exists.
std::filesystem::path find_plot_script(const std::filesystem::path& experiment_file);
// Draws the figures of the results under `dir` with $RAVE_PYTHON, else /usr/bin/python3 (which
// carries Debian's python3-matplotlib), else python3. InputError when there is no script or it
// fails.
void plot_experiment(const std::filesystem::path& dir,
                     const std::filesystem::path& experiment_file);

}  // namespace rave::experiment
