#include "rave/experiment/reports.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "rave/error.hpp"
#include "rave/experiment/statistics.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/csv.hpp"
#include "rave/io/number_format.hpp"
#include "rave/loader.hpp"

namespace rave::experiment {

namespace {

std::string csv_number(double value, const char* format = "%.4f") {
  return io::format_number(value, format, io::Medium::csv);
}

using io::csv_field;
using io::json_number;
using io::text_number;

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

template <class Item, class Format>
std::string json_list(const std::vector<Item>& items, Format format) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) text += (i ? ", " : "") + format(items[i]);
  return "[" + text + "]";
}

std::string json_vector(const Eigen::Vector3d& v) {
  return "[" + json_number(v.x()) + ", " + json_number(v.y()) + ", " + json_number(v.z()) + "]";
}

const std::string& pipeline_name(const ReportInput& in, const CellResult& r) {
  return in.experiment.pipelines[r.cell.pipeline].name;
}

const std::string& sequence_name(const ReportInput& in, const CellResult& r) {
  return in.experiment.sequences[r.cell.sequence].name;
}

std::string csv_row(const ReportInput& in, const CellResult& r) {
  const EvalSummary& s = r.score;
  std::string text = csv_field(pipeline_name(in, r)) + ',' + csv_field(sequence_name(in, r));
  for (std::size_t count : {r.scans, r.detections, s.truth_rows, s.emitted, s.ok, s.zero_velocity,
                            s.rejected, s.failed, s.scored}) {
    text += ',' + std::to_string(count);
  }
  text += ',' + (r.has_truth ? csv_number(s.coverage) : "") + ',';
  for (int k = 0; k < 3; ++k) text += csv_number(s.errors.rmse(k), "%.6f") + ',';
  for (int k = 0; k < 3; ++k) text += csv_number(s.errors.mae(k), "%.6f") + ',';
  text += csv_number(s.speed_rmse, "%.6f") + ',' + csv_number(r.timing.median_us, "%.2f") + ',' +
          csv_number(r.timing.p95_us, "%.2f") + ',' + csv_number(r.timing.mean_us, "%.2f") + ',' +
          csv_number(r.inliers.precision()) + ',' + csv_number(r.inliers.recall()) + ',' +
          csv_number(r.wall_seconds, "%.3f") + ',' + r.estimates_file;
  return text;
}

bool any_oracle(const ReportInput& in) {
  return std::any_of(in.cells.begin(), in.cells.end(),
                     [](const CellResult& r) { return std::isfinite(r.oracle_catastrophic_rate); });
}

// The value of swept `key` in the cell's pipeline; empty when its pipeline does not sweep it.
std::string sweep_value(const ReportInput& in, const CellResult& r, const std::string& key) {
  for (const SweepValue& v : in.experiment.pipelines[r.cell.pipeline].sweep_values) {
    if (v.key == key) return v.text;
  }
  return "";
}

// The columns only experiments with seeds, sweeps or statistics have, after `estimates`.
std::string csv_extra_header(const ReportInput& in) {
  std::string text;
  if (in.experiment.seeded) text += ",seed_index,seed";
  for (const std::string& key : in.experiment.sweep_keys) text += "," + key;
  if (in.experiment.statistics) text += ",error_norm_rmse,catastrophic_rate";
  if (in.experiment.statistics && any_oracle(in)) text += ",oracle_catastrophic_rate";
  return text;
}

std::string csv_extra(const ReportInput& in, const CellResult& r) {
  std::string text;
  if (in.experiment.seeded) {
    text += "," + std::to_string(r.cell.seed_index) + "," +
            (r.cell.seed ? std::to_string(*r.cell.seed) : "");
  }
  for (const std::string& key : in.experiment.sweep_keys) {
    text += "," + csv_field(sweep_value(in, r, key));
  }
  if (!in.experiment.statistics) return text;
  text += "," + csv_number(rmse_of(r.error_norms), "%.6f") + "," +
          csv_number(share_above(r.error_norms, in.experiment.catastrophic_bound), "%.6f");
  if (any_oracle(in)) text += "," + csv_number(r.oracle_catastrophic_rate, "%.6f");
  return text;
}

// The members only experiments with seeds, sweeps or statistics have.
std::string json_extra(const ReportInput& in, const CellResult& r) {
  std::string text;
  if (in.experiment.seeded) {
    text += ", \"seed_index\": " + std::to_string(r.cell.seed_index) +
            ", \"seed\": " + (r.cell.seed ? std::to_string(*r.cell.seed) : "null");
  }
  const auto& values = in.experiment.pipelines[r.cell.pipeline].sweep_values;
  if (!values.empty()) {
    text += ", \"sweep\": {";
    for (std::size_t i = 0; i < values.size(); ++i) {
      text += (i ? ", " : "") + json_string(values[i].key) + ": " + json_string(values[i].text);
    }
    text += "}";
  }
  if (!in.experiment.statistics) return text;
  text += ", \"error_norm_rmse\": " + json_number(rmse_of(r.error_norms)) +
          ", \"catastrophic_rate\": " +
          json_number(share_above(r.error_norms, in.experiment.catastrophic_bound)) +
          ", \"oracle_catastrophic_rate\": " + json_number(r.oracle_catastrophic_rate);
  return text;
}

// Only a cell that did not end ok carries its outcome, so ok runs read as before.
std::string outcome_json(const CellResult& r) {
  if (r.outcome == CellOutcome::ok) return {};
  return ", \"outcome\": " + json_string(outcome_name(r.outcome)) +
         ", \"outcome_detail\": " + json_string(r.outcome_detail);
}

// "n/a" for an ok cell without a figure; "crashed (SIGSEGV)", "timeout (5 s)", "failed (...)".
std::string missing_text(const CellResult& r) {
  if (r.outcome == CellOutcome::ok) return "n/a";
  return std::string(outcome_name(r.outcome)) + " (" + r.outcome_detail + ")";
}

// What a table shows for a (pipeline, sequence) without a scored run: the outcome of its first
// run that did not end ok ("crashed (SIGSEGV)", ...), else "n/a".
std::string unscored_text(std::span<const CellResult> cells, std::size_t pipeline,
                          std::size_t sequence) {
  for (const CellResult& r : cells) {
    if (r.cell.pipeline == pipeline && r.cell.sequence == sequence &&
        r.outcome != CellOutcome::ok) {
      return missing_text(r);
    }
  }
  return "n/a";
}

std::string json_cell(const ReportInput& in, const CellResult& r) {
  const EvalSummary& s = r.score;
  const auto count = [](const char* key, std::size_t n) {
    return std::string(", \"") + key + "\": " + std::to_string(n);
  };
  return "{\"pipeline\": " + json_string(pipeline_name(in, r)) +
         ", \"sequence\": " + json_string(sequence_name(in, r)) + count("scans", r.scans) +
         count("detections", r.detections) + count("truth_rows", s.truth_rows) +
         count("emitted", s.emitted) + count("ok", s.ok) + count("zero_velocity", s.zero_velocity) +
         count("rejected", s.rejected) + count("failed", s.failed) + count("scored", s.scored) +
         ", \"coverage\": " + (r.has_truth ? json_number(s.coverage) : "null") +
         ", \"rmse\": " + json_vector(s.errors.rmse) + ", \"mae\": " + json_vector(s.errors.mae) +
         ", \"speed_rmse\": " + json_number(s.speed_rmse) +
         ", \"median_us\": " + json_number(r.timing.median_us) +
         ", \"p95_us\": " + json_number(r.timing.p95_us) +
         ", \"mean_us\": " + json_number(r.timing.mean_us) +
         ", \"inlier_precision\": " + json_number(r.inliers.precision()) +
         ", \"inlier_recall\": " + json_number(r.inliers.recall()) +
         ", \"wall_s\": " + json_number(r.wall_seconds) +
         ", \"estimates\": " + json_string(r.estimates_file) + json_extra(in, r) + outcome_json(r) +
         "}";
}

// Per (pipeline, sequence) with scored runs: the per-axis RMSE, the mean over its seeds (the one
// run's own without seeds).
using CellIndex = std::map<std::pair<std::size_t, std::size_t>, Eigen::Vector3d>;

CellIndex scored_rmse(std::span<const CellResult> cells) {
  std::map<std::pair<std::size_t, std::size_t>, std::pair<Eigen::Vector3d, int>> sums;
  for (const CellResult& r : cells) {
    if (!r.has_truth || r.score.scored == 0) continue;
    auto& [sum, n] =
        sums.try_emplace({r.cell.pipeline, r.cell.sequence}, Eigen::Vector3d::Zero(), 0)
            .first->second;
    sum += r.score.errors.rmse;
    ++n;
  }
  CellIndex out;
  for (const auto& [key, sum] : sums) out[key] = sum.first / static_cast<double>(sum.second);
  return out;
}

// Per column and axis, the lowest finite RMSE of the table's pipelines.
std::vector<Eigen::Vector3d> best_per_column(const TableSpec& t, const CellIndex& cells) {
  std::vector<Eigen::Vector3d> best(t.sequences.size(), Eigen::Vector3d::Constant(INFINITY));
  for (std::size_t c = 0; c < t.sequences.size(); ++c) {
    for (std::size_t p : t.pipelines) {
      const auto it = cells.find({p, t.sequences[c]});
      if (it == cells.end()) continue;
      for (int k = 0; k < 3; ++k) {
        const double v = it->second(k);
        if (std::isfinite(v)) best[c](k) = std::min(best[c](k), v);
      }
    }
  }
  return best;
}

// "0.012 / **0.010** / 0.020": the observable axes, the column's best in bold.
std::string rmse_cell(const Eigen::Vector3d& rmse, const Eigen::Vector3d& best) {
  std::string cell;
  for (int k = 0; k < 3; ++k) {
    const double v = rmse(k);
    if (!std::isfinite(v)) continue;
    const std::string text = text_number(v, "%.3f");
    const bool is_best = text == text_number(best(k), "%.3f");
    cell += (cell.empty() ? "" : " / ") + (is_best ? "**" + text + "**" : text);
  }
  return cell;
}

std::string markdown_table(const ReportInput& in, const TableSpec& t, const CellIndex& cells) {
  std::string md = "\n## " + t.title + "\n\n| pipeline |";
  for (std::size_t s : t.sequences) md += " " + in.experiment.sequences[s].name + " |";
  md += "\n|---|";
  for (std::size_t i = 0; i < t.sequences.size(); ++i) md += "---|";
  md += "\n";
  const std::vector<Eigen::Vector3d> best = best_per_column(t, cells);
  for (std::size_t p : t.pipelines) {
    md += "| " + in.experiment.pipelines[p].label + " |";
    for (std::size_t c = 0; c < t.sequences.size(); ++c) {
      const auto it = cells.find({p, t.sequences[c]});
      md += " " +
            (it != cells.end() ? rmse_cell(it->second, best[c])
                               : unscored_text(in.cells, p, t.sequences[c])) +
            " |";
    }
    md += "\n";
  }
  return md;
}

std::string markdown_cell_row(const ReportInput& in, const CellResult& r) {
  const EvalSummary& s = r.score;
  std::string mae;
  for (int k = 0; k < 3; ++k) {
    if (std::isfinite(s.errors.mae(k))) {
      mae += (mae.empty() ? "" : " / ") + text_number(s.errors.mae(k), "%.3f");
    }
  }
  const std::string seed =
      in.experiment.seeded ? " (seed " + std::to_string(r.cell.seed_index) + ")" : "";
  return "| " + in.experiment.pipelines[r.cell.pipeline].label + " | " + sequence_name(in, r) +
         seed + " | " + std::to_string(r.scans) + " | " +
         (r.has_truth ? text_number(s.coverage, "%.3f") : "n/a") + " | " +
         (mae.empty() ? missing_text(r) : mae) + " | " + text_number(r.timing.median_us, "%.1f") +
         " | " + text_number(r.timing.p95_us, "%.1f") + " | " +
         text_number(r.inliers.precision(), "%.3f") + " | " +
         text_number(r.inliers.recall(), "%.3f") + " |\n";
}

// ▼ / ▲: RMSE significantly lower / higher than the baseline's (paired block bootstrap, 5 %).
std::string significance_mark(const GroupStatistics& g) {
  if (!g.versus_baseline) return "";
  const int sign = g.versus_baseline->significance();
  return sign < 0 ? " ▼" : sign > 0 ? " ▲" : "";
}

std::string rmse_statistics_cell(const GroupStatistics& g) {
  return text_number(g.rmse.mean, "%.4f") + " ±" + text_number(g.rmse.half_width, "%.4f") + " [" +
         text_number(g.bootstrap.low, "%.4f") + ", " + text_number(g.bootstrap.high, "%.4f") + "]" +
         significance_mark(g);
}

std::string baseline_cell(const GroupStatistics& g) {
  if (!g.versus_baseline) return "baseline";
  const BaselineComparison& c = *g.versus_baseline;
  return text_number(c.rmse_difference, "%+.4f") + " [" +
         text_number(c.difference_interval.low, "%+.4f") + ", " +
         text_number(c.difference_interval.high, "%+.4f") + "] p " +
         text_number(c.wilcoxon.p_value, "%.2g") + significance_mark(g);
}

std::string catastrophic_cell(const GroupStatistics& g, bool oracle) {
  std::string text = text_number(100.0 * g.catastrophic_rate, "%.2f");
  if (oracle) text += " / " + text_number(100.0 * g.oracle_catastrophic_rate, "%.2f");
  return text;
}

// One pipeline x sequence grid of the table's statistics, `cell` formatting each.
template <class Format>
std::string statistics_grid(const ReportInput& in, const TableSpec& t,
                            const std::vector<GroupStatistics>& stats, Format cell) {
  std::string md = "| pipeline |";
  for (std::size_t s : t.sequences) md += " " + in.experiment.sequences[s].name + " |";
  md += "\n|---|";
  for (std::size_t i = 0; i < t.sequences.size(); ++i) md += "---|";
  md += "\n";
  for (std::size_t p : t.pipelines) {
    md += "| " + in.experiment.pipelines[p].label + " |";
    for (std::size_t s : t.sequences) {
      const auto it = std::find_if(stats.begin(), stats.end(), [&](const GroupStatistics& g) {
        return g.pipeline == p && g.sequence == s;
      });
      md += " " + (it != stats.end() ? cell(*it) : std::string("n/a")) + " |";
    }
    md += "\n";
  }
  return md;
}

std::string markdown_statistics(const ReportInput& in, const TableSpec& t) {
  const std::vector<GroupStatistics> stats = table_statistics(in.experiment, t, in.cells);
  const std::string bound = text_number(in.experiment.catastrophic_bound, "%g");
  std::string md =
      "\n### " + t.title +
      ": intervals\n\nRMSE of the error norm |e| [m/s]: mean over seeds "
      "±95 % t half-width over seeds (0: run once), [95 % moving-block bootstrap over scans]";
  if (t.baseline) {
    md += "; ▼ / ▲: significantly lower / higher than the baseline " +
          in.experiment.pipelines[*t.baseline].label + " (paired block bootstrap, 5 %)";
  }
  md += ".\n\n" + statistics_grid(in, t, stats, rmse_statistics_cell);
  if (t.baseline) {
    md +=
        "\nRMSE |e| minus the baseline's on the scans both score [m/s], [95 % paired "
        "block bootstrap], p of Wilcoxon's signed-rank test on the per-scan |e|:\n\n" +
        statistics_grid(in, t, stats, baseline_cell);
  }
  const bool oracle = std::any_of(stats.begin(), stats.end(), [](const GroupStatistics& g) {
    return std::isfinite(g.oracle_catastrophic_rate);
  });
  md += "\nCatastrophic rate [%]: scans with |e| > " + bound + " m/s" +
        (oracle ? " / with |e| > 0.3 m/s and > 5x the oracle's |e| (issue 10)" : "") +
        ", mean over seeds:\n\n" + statistics_grid(in, t, stats, [&](const GroupStatistics& g) {
          return catastrophic_cell(g, oracle && std::isfinite(g.oracle_catastrophic_rate));
        });
  return md;
}

std::string statistics_row(const ReportInput& in, const TableSpec& t, const GroupStatistics& g) {
  const Experiment& ex = in.experiment;
  std::string text = csv_field(t.name) + ',' + csv_field(ex.pipelines[g.pipeline].name) + ',' +
                     csv_field(ex.sequences[g.sequence].name);
  for (const std::string& key : ex.sweep_keys) {
    std::string value;
    for (const SweepValue& v : ex.pipelines[g.pipeline].sweep_values) {
      if (v.key == key) value = v.text;
    }
    text += ',' + csv_field(value);
  }
  text += ',' + std::to_string(g.seeds) + ',' + csv_number(g.rmse.mean, "%.6f") + ',' +
          csv_number(g.rmse.low(), "%.6f") + ',' + csv_number(g.rmse.high(), "%.6f") + ',' +
          csv_number(g.bootstrap.low, "%.6f") + ',' + csv_number(g.bootstrap.high, "%.6f") + ',' +
          std::to_string(g.bootstrap.block_length) + ',' + csv_number(g.catastrophic_rate, "%.6f") +
          ',' + csv_number(g.oracle_catastrophic_rate, "%.6f") + ',';
  if (!g.versus_baseline) return text + (t.baseline ? "baseline" : "") + ",,,,,,,\n";
  const BaselineComparison& c = *g.versus_baseline;
  return text + csv_field(ex.pipelines[c.baseline].name) + ',' + std::to_string(c.paired_scans) +
         ',' + csv_number(c.rmse_difference, "%.6f") + ',' +
         csv_number(c.difference_interval.low, "%.6f") + ',' +
         csv_number(c.difference_interval.high, "%.6f") + ',' + csv_number(c.wilcoxon.z, "%.4f") +
         ',' + csv_number(c.wilcoxon.p_value, "%.6g") + ',' + std::to_string(c.significance()) +
         '\n';
}

}  // namespace

std::string results_statistics_csv(const ReportInput& in) {
  std::string text = "table,pipeline,sequence";
  for (const std::string& key : in.experiment.sweep_keys) text += "," + key;
  text +=
      ",seeds,rmse_mean,rmse_t_low,rmse_t_high,rmse_bootstrap_low,rmse_bootstrap_high,"
      "block_length,catastrophic_rate,oracle_catastrophic_rate,baseline,paired_scans,"
      "rmse_difference,difference_low,difference_high,wilcoxon_z,wilcoxon_p,significance\n";
  for (const TableSpec& t : in.experiment.tables) {
    for (const GroupStatistics& g : table_statistics(in.experiment, t, in.cells)) {
      text += statistics_row(in, t, g);
    }
  }
  return text;
}

std::string results_csv(const ReportInput& in) {
  std::string text =
      std::string() +
      "pipeline,sequence,scans,detections,truth_rows,emitted,ok,zero_velocity,rejected,failed,"
      "scored,coverage,rmse_vx,rmse_vy,rmse_vz,mae_vx,mae_vy,mae_vz,speed_rmse,median_us,p95_us,"
      "mean_us,inlier_precision,inlier_recall,wall_s,estimates" +
      csv_extra_header(in) + "\n";
  for (const CellResult& r : in.cells) text += csv_row(in, r) + csv_extra(in, r) + "\n";
  return text;
}

std::string results_json(const ReportInput& in) {
  const Experiment& ex = in.experiment;
  const auto pipeline = [](const PipelineSpec& p) {
    return "{\"name\": " + json_string(p.name) + ", \"label\": " + json_string(p.label) +
           ", \"config\": " + json_string(p.config.file.string()) + "}";
  };
  std::size_t index = 0;
  const auto sequence = [&](const SequenceSpec& s) {
    const bool truth = index < in.sequence_has_truth.size() && in.sequence_has_truth[index++];
    return "{\"name\": " + json_string(s.name) + ", \"path\": " + json_string(s.path.string()) +
           ", \"truth\": " + (truth ? json_string("truth/" + file_name(s.name) + ".csv") : "null") +
           "}";
  };
  std::string text = "{\n  \"experiment\": " + json_string(ex.file.string()) +
                     ",\n  \"threads\": " + std::to_string(in.threads) +
                     ",\n  \"wall_s\": " + json_number(in.wall_seconds) +
                     ",\n  \"pipelines\": " + json_list(ex.pipelines, pipeline) +
                     ",\n  \"sequences\": " + json_list(ex.sequences, sequence) +
                     ",\n  \"plot_pipelines\": " + json_list(ex.plot_pipelines, json_string) +
                     ",\n  \"runs\": [\n";
  for (std::size_t i = 0; i < in.cells.size(); ++i) {
    text += "    " + json_cell(in, in.cells[i]) + (i + 1 < in.cells.size() ? "," : "") + "\n";
  }
  return text + "  ]\n}\n";
}

std::string results_markdown(const ReportInput& in) {
  const CellIndex cells = scored_rmse(in.cells);
  std::string md = "# Experiment " + in.experiment.file.filename().string() + "\n\n" +
                   std::to_string(in.cells.size()) + " runs on " + std::to_string(in.threads) +
                   " threads in " + text_number(in.wall_seconds, "%.1f") +
                   " s. RMSE in m/s as vx / vy / vz (vz omitted where the data is 2-D); bold: "
                   "the best of the column for that axis. Errors are over the emitted estimates; "
                   "a pipeline that fails or is filtered out on a scan loses coverage instead.\n";
  for (const TableSpec& t : in.experiment.tables) {
    md += markdown_table(in, t, cells);
    if (in.experiment.statistics) md += markdown_statistics(in, t);
  }
  md +=
      "\n## Per run\n\n"
      "| pipeline | sequence | scans | coverage | MAE vx / vy / vz [m/s] | median [µs] | "
      "p95 [µs] | inlier precision | inlier recall |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const CellResult& r : in.cells) md += markdown_cell_row(in, r);
  return md;
}

void write_file(const std::filesystem::path& file, const std::string& text) {
  io::AtomicFile out(file);
  out.write(text);
  out.commit();
}

void write_reports(const std::filesystem::path& dir, const ReportInput& input) {
  write_file(dir / "results.csv", results_csv(input));
  write_file(dir / "results.json", results_json(input));
  write_file(dir / "results.md", results_markdown(input));
  if (input.experiment.statistics) {
    write_file(dir / "statistics.csv", results_statistics_csv(input));
  }
}

std::filesystem::path find_plot_script(const std::filesystem::path& experiment_file) {
  const char* env = std::getenv("RAVE_PLOT_SCRIPT");
  if (env != nullptr && *env != '\0') return env;
  const std::filesystem::path exe = rave::executable_dir();
  for (const auto& candidate :
       {exe / "../../tools/plot_experiment.py", exe / "../share/rave/tools/plot_experiment.py",
        experiment_file.parent_path() / "../../tools/plot_experiment.py",
        std::filesystem::path(RAVE_SOURCE_TOOLS_DIR) / "plot_experiment.py"}) {
    std::error_code error;
    if (std::filesystem::exists(candidate, error)) return candidate.lexically_normal();
  }
  return {};
}

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string python_interpreter() {
  const char* env = std::getenv("RAVE_PYTHON");
  if (env != nullptr && *env != '\0') return env;
  // A python3 first on PATH (pyenv, a venv) may lack Debian's python3-matplotlib.
  std::error_code error;
  return std::filesystem::exists("/usr/bin/python3", error) ? "/usr/bin/python3" : "python3";
}

}  // namespace

void plot_experiment(const std::filesystem::path& dir,
                     const std::filesystem::path& experiment_file) {
  const std::filesystem::path script = find_plot_script(experiment_file);
  if (script.empty()) {
    throw InputError(
        "--plots: expected tools/plot_experiment.py beside the build or install (or "
        "$RAVE_PLOT_SCRIPT), found none");
  }
  const std::string command = shell_quote(python_interpreter()) + " " +
                              shell_quote(script.string()) + " " + shell_quote(dir.string());
  const int status = std::system(command.c_str());
  if (status != 0) {
    throw InputError("--plots: " + command + " failed (exit status " + std::to_string(status) +
                     "); it needs python3-matplotlib");
  }
}

}  // namespace rave::experiment
