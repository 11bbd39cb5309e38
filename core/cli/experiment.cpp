// rave experiment: pipelines x sequences, scored, tabulated in the paper's layout.
//
// An experiment file (TOML) names pipelines (config files, optionally with the filter or the
// zero-velocity stage switched), sequences (anything open_source() reads, including
// synthetic:NAME) and tables (which pipelines against which sequences). Every pipeline x sequence
// run goes to a worker thread; each run has its own Pipeline (its own plugin instances) while the
// PluginRegistry and the loaded scans are shared read-only. A run's result depends only on its
// pipeline and sequence, never on the thread or the order it ran in.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <toml++/toml.h>
#include <vector>

#include "args.hpp"
#include "rave/config.hpp"
#include "rave/eval.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::cli {

namespace {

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
    "  [[table]]     name, title, pipelines = [...], sequences = [...] (default: all)\n"
    "  [plots]       pipelines = [...] drawn against the truth over time\n";

std::string line_of(const toml::node& node) {
  return std::to_string(node.source().begin.line);
}

// Reads keys of one TOML table with messages naming the file, line and key.
struct TomlTable {
  const toml::table& table;
  std::string file;
  std::string where;  // e.g. "[[pipeline]] 2"

  std::string prefix(const toml::node& node) const { return file + ":" + line_of(node) + ": " + where + ": "; }
  std::string prefix() const { return file + ":" + line_of(table) + ": " + where + ": "; }

  void check_keys(const std::set<std::string>& allowed) const {
    for (const auto& [key, node] : table) {
      if (allowed.count(std::string(key.str())) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw InputError(prefix(node) + "unknown key '" + std::string(key.str()) + "', expected one of " + list);
      }
    }
  }
  std::optional<std::string> string(const std::string& key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_string()) throw InputError(prefix(*node) + "key '" + key + "': expected a string");
    return std::string(*node->value<std::string_view>());
  }
  std::string require_string(const std::string& key) const {
    auto value = string(key);
    if (!value) throw InputError(prefix() + "expected the key '" + key + "'");
    return *value;
  }
  std::optional<bool> boolean(const std::string& key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_boolean()) throw InputError(prefix(*node) + "key '" + key + "': expected true or false");
    return *node->value<bool>();
  }
  std::optional<int64_t> integer(const std::string& key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_integer()) throw InputError(prefix(*node) + "key '" + key + "': expected an integer");
    return *node->value<int64_t>();
  }
  std::optional<std::vector<std::string>> strings(const std::string& key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    const toml::array* array = node->as_array();
    std::vector<std::string> out;
    if (array != nullptr) {
      for (const toml::node& item : *array) {
        if (!item.is_string()) break;
        out.emplace_back(*item.value<std::string_view>());
      }
    }
    if (array == nullptr || out.size() != array->size()) {
      throw InputError(prefix(*node) + "key '" + key + "': expected an array of strings");
    }
    return out;
  }
  std::optional<Eigen::Vector3d> vector3(const std::string& key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    const toml::array* array = node->as_array();
    Eigen::Vector3d v;
    bool ok = array != nullptr && array->size() == 3;
    for (std::size_t i = 0; ok && i < 3; ++i) {
      const auto x = (*array)[i].value<double>();
      ok = x.has_value() && std::isfinite(*x);
      if (ok) v(static_cast<Eigen::Index>(i)) = *x;
    }
    if (!ok) throw InputError(prefix(*node) + "key '" + key + "': expected an array of 3 finite numbers");
    return v;
  }
};

std::filesystem::path relative_to(const std::filesystem::path& base, const std::string& path) {
  if (io::is_synthetic_spec(path)) return path;
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

struct PipelineSpec {
  std::string name, label;
  Config config;
};

struct SequenceSpec {
  std::string name;
  std::filesystem::path path;
  io::SourceOptions options;
  // Loaded once, shared read-only by the runs.
  std::vector<Scan> scans;
  std::vector<TruthSample> truth;
  bool has_truth = false;
  std::vector<std::string> notes;
};

struct TableSpec {
  std::string name, title;
  std::vector<std::size_t> pipelines, sequences;
};

struct Experiment {
  std::filesystem::path file;
  int threads = 2;
  std::vector<PipelineSpec> pipelines;
  std::vector<SequenceSpec> sequences;
  std::vector<TableSpec> tables;
  std::vector<std::string> plot_pipelines;
};

const toml::array* array_of_tables(const toml::table& root, const std::string& key, const std::string& file,
                                   bool required) {
  const toml::node* node = root.get(key);
  if (node == nullptr) {
    if (required) throw InputError(file + ": expected at least one [[" + key + "]] table");
    return nullptr;
  }
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    throw InputError(file + ":" + line_of(*node) + ": '" + key + "': expected [[" + key + "]] tables");
  }
  return array;
}

std::size_t index_of(const std::vector<std::string>& names, const std::string& name, const std::string& what,
                     const std::string& where) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(where + "unknown " + what + " '" + name + "', expected one of " + list);
  }
  return static_cast<std::size_t>(it - names.begin());
}

// `sequences_optional`: the command line gives the sequence (--scans), so the file may have none.
Experiment load_experiment(const std::filesystem::path& file, bool sequences_optional) {
  Experiment ex;
  ex.file = file;
  const std::string name = file.string();
  toml::table root;
  try {
    root = toml::parse_file(name);
  } catch (const toml::parse_error& e) {
    throw InputError(name + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  const std::filesystem::path base = file.parent_path();
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (k != "experiment" && k != "pipeline" && k != "sequence" && k != "table" && k != "plots") {
      throw InputError(name + ":" + line_of(node) + ": unknown table '" + k +
                       "', expected [experiment], [[pipeline]], [[sequence]], [[table]] or [plots]");
    }
  }
  if (const toml::table* t = root["experiment"].as_table()) {
    const TomlTable r{*t, name, "[experiment]"};
    r.check_keys({"threads"});
    if (auto threads = r.integer("threads")) {
      if (*threads < 1 || *threads > 256) throw InputError(r.prefix() + "key 'threads': expected 1 to 256");
      ex.threads = static_cast<int>(*threads);
    }
  }
  std::vector<std::string> pipeline_names, sequence_names;
  int index = 0;
  for (const toml::node& node : *array_of_tables(root, "pipeline", name, true)) {
    const TomlTable r{*node.as_table(), name, "[[pipeline]] " + std::to_string(++index)};
    r.check_keys({"name", "label", "config", "filter", "zero_velocity"});
    PipelineSpec p;
    p.name = r.require_string("name");
    p.label = r.string("label").value_or(p.name);
    if (std::find(pipeline_names.begin(), pipeline_names.end(), p.name) != pipeline_names.end()) {
      throw InputError(r.prefix() + "key 'name': expected a unique name, found '" + p.name + "' twice");
    }
    p.config = load_config(relative_to(base, r.require_string("config")));
    if (auto filter = r.boolean("filter")) p.config.pipeline.filter.enabled = *filter;
    if (auto zero = r.boolean("zero_velocity")) p.config.pipeline.zero_velocity.enabled = *zero;
    pipeline_names.push_back(p.name);
    ex.pipelines.push_back(std::move(p));
  }
  index = 0;
  const toml::array* sequence_tables = array_of_tables(root, "sequence", name, !sequences_optional);
  for (const toml::node& node : sequence_tables != nullptr ? *sequence_tables : toml::array{}) {
    const TomlTable r{*node.as_table(), name, "[[sequence]] " + std::to_string(++index)};
    r.check_keys({"name", "path", "truth", "topic", "fields", "truth_topic", "radar_translation",
                  "radar_rpy_deg"});
    SequenceSpec s;
    s.name = r.require_string("name");
    if (std::find(sequence_names.begin(), sequence_names.end(), s.name) != sequence_names.end()) {
      throw InputError(r.prefix() + "key 'name': expected a unique name, found '" + s.name + "' twice");
    }
    s.path = relative_to(base, r.require_string("path"));
    if (auto truth = r.string("truth")) s.options.truth = relative_to(base, *truth);
    s.options.topic = r.string("topic").value_or("");
    s.options.fields = r.string("fields").value_or("");
    s.options.truth_topic = r.string("truth_topic").value_or("");
    if (auto t = r.vector3("radar_translation")) s.options.radar_translation = *t;
    if (auto rpy = r.vector3("radar_rpy_deg")) {
      const Eigen::Vector3d a = *rpy * (std::numbers::pi / 180.0);
      s.options.radar_rotation = Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX());
    }
    sequence_names.push_back(s.name);
    ex.sequences.push_back(std::move(s));
  }
  index = 0;
  if (const toml::array* tables = array_of_tables(root, "table", name, false)) {
    for (const toml::node& node : *tables) {
      const TomlTable r{*node.as_table(), name, "[[table]] " + std::to_string(++index)};
      r.check_keys({"name", "title", "pipelines", "sequences"});
      TableSpec t;
      t.name = r.require_string("name");
      t.title = r.string("title").value_or(t.name);
      for (const auto& p : r.strings("pipelines").value_or(pipeline_names)) {
        t.pipelines.push_back(index_of(pipeline_names, p, "pipeline", r.prefix()));
      }
      for (const auto& s : r.strings("sequences").value_or(sequence_names)) {
        t.sequences.push_back(index_of(sequence_names, s, "sequence", r.prefix()));
      }
      ex.tables.push_back(std::move(t));
    }
  } else {
    TableSpec t{"all", "All pipelines", {}, {}};
    for (std::size_t i = 0; i < ex.pipelines.size(); ++i) t.pipelines.push_back(i);
    for (std::size_t i = 0; i < ex.sequences.size(); ++i) t.sequences.push_back(i);
    ex.tables.push_back(std::move(t));
  }
  if (const toml::table* t = root["plots"].as_table()) {
    const TomlTable r{*t, name, "[plots]"};
    r.check_keys({"pipelines"});
    for (const auto& p : r.strings("pipelines").value_or(std::vector<std::string>{})) {
      index_of(pipeline_names, p, "pipeline", r.prefix());
      ex.plot_pipelines.push_back(p);
    }
  }
  return ex;
}

// Runs fn(i) for i in [0, n) on `threads` threads; the first exception is rethrown.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn fn) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

struct RunResult {
  std::size_t pipeline = 0, sequence = 0;
  EvalSummary summary;
  bool has_truth = false;
  std::size_t scans = 0, detections = 0;
  double median_us = NAN, p95_us = NAN, mean_us = NAN;
  bool has_labels = false;
  double precision = NAN, recall = NAN;
  double wall_seconds = 0.0;
  std::string estimates_file;
};

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(position));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (position - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

std::string file_name(std::string name) {
  for (char& c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  }
  return name;
}

RunResult run_one(const PipelineSpec& spec, const SequenceSpec& sequence, const PluginRegistry& registry,
                  const std::filesystem::path& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  Pipeline pipeline(spec.config, registry);
  const io::EstimateColumns columns{false};
  std::string text = io::estimates_header(columns);
  std::vector<EstimateForEval> for_eval;
  std::vector<std::string> statuses;
  std::vector<double> times;
  for_eval.reserve(sequence.scans.size());
  statuses.reserve(sequence.scans.size());
  times.reserve(sequence.scans.size());
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t k = 0; k < sequence.scans.size(); ++k) {
    const Scan& scan = sequence.scans[k];
    const ScanEstimate e = pipeline.process(scan, k);
    text += io::format_estimate(e, columns);
    statuses.emplace_back(status_name(e.status));
    for_eval.push_back({e.stamp, e.emitted(), {}, e.velocity, e.dimensions == 3});
    times.push_back(e.runtime_us);
    r.detections += scan.size();
    if (scan.has_labels()) {
      r.has_labels = true;
      for (std::size_t i = 0; i < scan.size(); ++i) {
        if (scan.label[i] < 0) continue;
        const bool inlier = e.inlier_mask[i] != 0, is_static = scan.label[i] == 1;
        tp += inlier && is_static;
        fp += inlier && !is_static;
        fn += !inlier && is_static;
      }
    }
  }
  // status is a view: point it at the stable strings only now that `statuses` stops growing.
  for (std::size_t k = 0; k < for_eval.size(); ++k) for_eval[k].status = statuses[k];
  r.scans = sequence.scans.size();
  r.has_truth = sequence.has_truth;
  if (sequence.has_truth) {
    r.summary = evaluate(for_eval, sequence.truth);
  } else {
    r.summary = evaluate(for_eval, {});
  }
  r.median_us = quantile(times, 0.5);
  r.p95_us = quantile(times, 0.95);
  double total = 0.0;
  for (double t : times) total += t;
  r.mean_us = times.empty() ? NAN : total / static_cast<double>(times.size());
  if (r.has_labels) {
    r.precision = tp + fp > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp) : NAN;
    r.recall = tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : NAN;
  }
  r.estimates_file = "estimates/" + file_name(spec.name) + "__" + file_name(sequence.name) + ".csv";
  io::AtomicFile out(out_dir / r.estimates_file);
  out.write(text);
  out.commit();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::string number(double value, const char* format = "%.4f") {
  if (!std::isfinite(value)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string json_number(double value, const char* format = "%.6g") {
  return std::isfinite(value) ? number(value, format) : "null";
}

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

std::string results_csv(const Experiment& ex, const std::vector<RunResult>& runs) {
  std::string text =
      "pipeline,sequence,scans,detections,truth_rows,emitted,ok,zero_velocity,rejected,failed,scored,"
      "coverage,rmse_vx,rmse_vy,rmse_vz,mae_vx,mae_vy,mae_vz,speed_rmse,median_us,p95_us,mean_us,"
      "inlier_precision,inlier_recall,wall_s,estimates\n";
  for (const RunResult& r : runs) {
    const EvalSummary& s = r.summary;
    text += ex.pipelines[r.pipeline].name + ',' + ex.sequences[r.sequence].name + ',' + std::to_string(r.scans) +
            ',' + std::to_string(r.detections) + ',' + std::to_string(s.truth_rows) + ',' +
            std::to_string(s.emitted) + ',' + std::to_string(s.ok) + ',' + std::to_string(s.zero_velocity) + ',' +
            std::to_string(s.rejected) + ',' + std::to_string(s.failed) + ',' + std::to_string(s.scored) + ',' +
            (r.has_truth ? number(s.coverage) : "") + ',';
    for (int k = 0; k < 3; ++k) text += number(s.errors.rmse(k), "%.6f") + ',';
    for (int k = 0; k < 3; ++k) text += number(s.errors.mae(k), "%.6f") + ',';
    text += number(s.speed_rmse, "%.6f") + ',' + number(r.median_us, "%.2f") + ',' + number(r.p95_us, "%.2f") +
            ',' + number(r.mean_us, "%.2f") + ',' + number(r.precision) + ',' + number(r.recall) + ',' +
            number(r.wall_seconds, "%.3f") + ',' + r.estimates_file + '\n';
  }
  return text;
}

std::string results_json(const Experiment& ex, const std::vector<RunResult>& runs, double wall_seconds,
                         int threads) {
  std::string text = "{\n  \"experiment\": " + json_string(ex.file.string()) + ",\n  \"threads\": " +
                     std::to_string(threads) + ",\n  \"wall_s\": " + json_number(wall_seconds) +
                     ",\n  \"pipelines\": [";
  for (std::size_t i = 0; i < ex.pipelines.size(); ++i) {
    const PipelineSpec& p = ex.pipelines[i];
    text += std::string(i ? ", " : "") + "{\"name\": " + json_string(p.name) + ", \"label\": " +
            json_string(p.label) + ", \"config\": " + json_string(p.config.file.string()) + "}";
  }
  text += "],\n  \"sequences\": [";
  for (std::size_t i = 0; i < ex.sequences.size(); ++i) {
    const SequenceSpec& s = ex.sequences[i];
    text += std::string(i ? ", " : "") + "{\"name\": " + json_string(s.name) + ", \"path\": " +
            json_string(s.path.string()) + ", \"truth\": " +
            (s.has_truth ? json_string("truth/" + file_name(s.name) + ".csv") : "null") + "}";
  }
  text += "],\n  \"plot_pipelines\": [";
  for (std::size_t i = 0; i < ex.plot_pipelines.size(); ++i) {
    text += std::string(i ? ", " : "") + json_string(ex.plot_pipelines[i]);
  }
  text += "],\n  \"runs\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunResult& r = runs[i];
    const EvalSummary& s = r.summary;
    const auto vec = [](const Eigen::Vector3d& v) {
      return "[" + json_number(v.x()) + ", " + json_number(v.y()) + ", " + json_number(v.z()) + "]";
    };
    text += "    {\"pipeline\": " + json_string(ex.pipelines[r.pipeline].name) +
            ", \"sequence\": " + json_string(ex.sequences[r.sequence].name) +
            ", \"scans\": " + std::to_string(r.scans) + ", \"detections\": " + std::to_string(r.detections) +
            ", \"truth_rows\": " + std::to_string(s.truth_rows) + ", \"emitted\": " + std::to_string(s.emitted) +
            ", \"ok\": " + std::to_string(s.ok) + ", \"zero_velocity\": " + std::to_string(s.zero_velocity) +
            ", \"rejected\": " + std::to_string(s.rejected) + ", \"failed\": " + std::to_string(s.failed) +
            ", \"scored\": " + std::to_string(s.scored) +
            ", \"coverage\": " + (r.has_truth ? json_number(s.coverage) : "null") +
            ", \"rmse\": " + vec(s.errors.rmse) + ", \"mae\": " + vec(s.errors.mae) +
            ", \"speed_rmse\": " + json_number(s.speed_rmse) + ", \"median_us\": " + json_number(r.median_us) +
            ", \"p95_us\": " + json_number(r.p95_us) + ", \"mean_us\": " + json_number(r.mean_us) +
            ", \"inlier_precision\": " + json_number(r.precision) +
            ", \"inlier_recall\": " + json_number(r.recall) + ", \"wall_s\": " + json_number(r.wall_seconds) +
            ", \"estimates\": " + json_string(r.estimates_file) + "}" + (i + 1 < runs.size() ? "," : "") + "\n";
  }
  return text + "  ]\n}\n";
}

std::string results_markdown(const Experiment& ex, const std::vector<RunResult>& runs, double wall_seconds,
                             int threads) {
  std::map<std::pair<std::size_t, std::size_t>, const RunResult*> by_key;
  for (const RunResult& r : runs) by_key[{r.pipeline, r.sequence}] = &r;
  std::string md = "# Experiment " + ex.file.filename().string() + "\n\n" + std::to_string(runs.size()) +
                   " runs on " + std::to_string(threads) + " threads in " + number(wall_seconds, "%.1f") +
                   " s. RMSE in m/s as vx / vy / vz (vz omitted where the data is 2-D); bold: the best " +
                   "of the column for that axis. Errors are over the emitted estimates; a pipeline that " +
                   "fails or is filtered out on a scan loses coverage instead.\n";
  for (const TableSpec& t : ex.tables) {
    md += "\n## " + t.title + "\n\n| pipeline |";
    for (std::size_t s : t.sequences) md += " " + ex.sequences[s].name + " |";
    md += "\n|---|";
    for (std::size_t i = 0; i < t.sequences.size(); ++i) md += "---|";
    md += "\n";
    // Best per column and axis.
    std::vector<Eigen::Vector3d> best(t.sequences.size(), Eigen::Vector3d::Constant(INFINITY));
    for (std::size_t c = 0; c < t.sequences.size(); ++c) {
      for (std::size_t p : t.pipelines) {
        const auto it = by_key.find({p, t.sequences[c]});
        if (it == by_key.end()) continue;
        for (int k = 0; k < 3; ++k) {
          const double v = it->second->summary.errors.rmse(k);
          if (std::isfinite(v)) best[c](k) = std::min(best[c](k), v);
        }
      }
    }
    for (std::size_t p : t.pipelines) {
      md += "| " + ex.pipelines[p].label + " |";
      for (std::size_t c = 0; c < t.sequences.size(); ++c) {
        const auto it = by_key.find({p, t.sequences[c]});
        if (it == by_key.end() || !it->second->has_truth || it->second->summary.scored == 0) {
          md += " n/a |";
          continue;
        }
        std::string cell;
        for (int k = 0; k < 3; ++k) {
          const double v = it->second->summary.errors.rmse(k);
          if (!std::isfinite(v)) continue;
          const std::string text = number(v, "%.3f");
          cell += (cell.empty() ? "" : " / ") + (number(v, "%.3f") == number(best[c](k), "%.3f") ? "**" + text + "**" : text);
        }
        md += " " + cell + " |";
      }
      md += "\n";
    }
  }
  md += "\n## Per run\n\n"
        "| pipeline | sequence | scans | coverage | MAE vx / vy / vz [m/s] | median [µs] | p95 [µs] | "
        "inlier precision | inlier recall |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const RunResult& r : runs) {
    const EvalSummary& s = r.summary;
    std::string mae;
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(s.errors.mae(k))) mae += (mae.empty() ? "" : " / ") + number(s.errors.mae(k), "%.3f");
    }
    md += "| " + ex.pipelines[r.pipeline].label + " | " + ex.sequences[r.sequence].name + " | " +
          std::to_string(r.scans) + " | " + (r.has_truth ? number(s.coverage, "%.3f") : "n/a") + " | " +
          (mae.empty() ? "n/a" : mae) + " | " + number(r.median_us, "%.1f") + " | " + number(r.p95_us, "%.1f") +
          " | " + (r.has_labels ? number(r.precision, "%.3f") : "n/a") + " | " +
          (r.has_labels ? number(r.recall, "%.3f") : "n/a") + " |\n";
  }
  return md;
}

void write_file(const std::filesystem::path& file, const std::string& text) {
  io::AtomicFile out(file);
  out.write(text);
  out.commit();
}

std::filesystem::path executable_dir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : self.parent_path();
}

// tools/plot_experiment.py: beside a build tree (build/bin/rave -> tools/), in an install
// (bin/rave -> share/rave/tools/), or relative to the experiment file (configs/experiments/).
std::filesystem::path find_plot_script(const std::filesystem::path& experiment_file) {
  const char* env = std::getenv("RAVE_PLOT_SCRIPT");
  if (env != nullptr && *env != '\0') return env;
  const std::filesystem::path exe = executable_dir();
  for (const auto& candidate :
       {exe / "../../tools/plot_experiment.py", exe / "../share/rave/tools/plot_experiment.py",
        experiment_file.parent_path() / "../../tools/plot_experiment.py"}) {
    std::error_code error;
    if (std::filesystem::exists(candidate, error)) return candidate.lexically_normal();
  }
  return {};
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

int run_experiment(int argc, char** argv) {
  const Args args(argc, argv, 2,
                  {"--out", "--threads", "--scans", "--name", "--topic", "--fields", "--truth",
                   "--truth-topic"},
                  {"--plots"});
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one experiment file");
  const bool one_sequence = args.has("--scans");
  for (const char* option : {"--name", "--topic", "--fields", "--truth", "--truth-topic"}) {
    if (args.has(option) && !one_sequence) {
      throw UsageError(std::string(option) + " describes the sequence of --scans, which is missing");
    }
  }
  if (args.has("--truth") && args.has("--truth-topic")) {
    throw UsageError("--truth and --truth-topic: expected one source of ground truth, found both");
  }
  const auto start = std::chrono::steady_clock::now();
  Experiment ex = load_experiment(args.positional()[0], one_sequence);
  if (one_sequence) {
    SequenceSpec s;
    s.path = args.value("--scans");
    s.name = args.has("--name") ? args.value("--name") : s.path.stem().string();
    if (s.name.empty()) s.name = s.path.filename().string();  // e.g. synthetic:NAME
    s.options.topic = args.value("--topic");
    s.options.fields = args.value("--fields");
    s.options.truth = args.value("--truth");
    s.options.truth_topic = args.value("--truth-topic");
    ex.sequences.assign(1, std::move(s));
    for (TableSpec& t : ex.tables) t.sequences.assign(1, 0);
  }
  const std::filesystem::path out_dir = args.require("--out");
  int threads = ex.threads;
  if (args.has("--threads")) {
    const std::string t = args.value("--threads");
    char* end = nullptr;
    const long n = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || n < 1 || n > 256) {
      throw UsageError("--threads: expected 1 to 256, found '" + t + "'");
    }
    threads = static_cast<int>(n);
  }
  std::error_code error;
  std::filesystem::create_directories(out_dir / "estimates", error);
  std::filesystem::create_directories(out_dir / "truth", error);
  if (error) throw InputError(out_dir.string() + ": cannot create the output folder: " + error.message());

  // One registry for every pipeline: the union of their search paths, loaded once.
  std::vector<std::filesystem::path> search;
  for (const PipelineSpec& p : ex.pipelines) {
    for (const auto& entry : PluginRegistry::search_path(&p.config)) {
      if (std::find(search.begin(), search.end(), entry) == search.end()) search.push_back(entry);
    }
  }
  PluginRegistry registry;
  registry.load_path(search);
  // Fail on a bad pipeline before loading any data.
  for (const PipelineSpec& p : ex.pipelines) Pipeline check(p.config, registry);

  const bool tty = isatty(fileno(stderr)) != 0;
  parallel_for(ex.sequences.size(), threads, [&](std::size_t i) {
    SequenceSpec& s = ex.sequences[i];
    const auto source = io::open_source(s.path, s.options);
    s.scans = io::read_all(*source);
    if (const auto* truth = source->truth()) {
      s.truth = *truth;
      s.has_truth = true;
    }
    s.notes = source->notes();
  });
  for (const SequenceSpec& s : ex.sequences) {
    for (const std::string& note : s.notes) std::fprintf(stderr, "rave experiment: %s: %s\n", s.name.c_str(), note.c_str());
    if (!s.has_truth) std::fprintf(stderr, "rave experiment: %s: no ground truth; only timing is reported\n", s.name.c_str());
    if (!s.has_truth) continue;
    write_file(out_dir / "truth" / (file_name(s.name) + ".csv"), io::format_truth_csv(s.truth));
  }

  // Only the runs some table (or plot) needs.
  std::set<std::pair<std::size_t, std::size_t>> wanted;
  for (const TableSpec& t : ex.tables) {
    for (std::size_t p : t.pipelines) {
      for (std::size_t s : t.sequences) wanted.insert({p, s});
    }
  }
  std::vector<std::pair<std::size_t, std::size_t>> jobs(wanted.begin(), wanted.end());
  // Longest sequences first keeps both threads busy to the end.
  std::stable_sort(jobs.begin(), jobs.end(), [&](const auto& a, const auto& b) {
    return ex.sequences[a.second].scans.size() > ex.sequences[b.second].scans.size();
  });
  std::vector<RunResult> runs(jobs.size());
  std::atomic<std::size_t> done{0};
  std::mutex progress;
  parallel_for(jobs.size(), threads, [&](std::size_t i) {
    const auto [p, s] = jobs[i];
    runs[i] = run_one(ex.pipelines[p], ex.sequences[s], registry, out_dir);
    runs[i].pipeline = p;
    runs[i].sequence = s;
    const std::size_t finished = ++done;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::lock_guard lock(progress);
    std::fprintf(stderr, "%srave experiment: [%zu/%zu] %.1f s  %s x %s%s", tty ? "\r\033[K" : "", finished,
                 jobs.size(), elapsed, ex.pipelines[p].name.c_str(), ex.sequences[s].name.c_str(),
                 tty && finished < jobs.size() ? "" : "\n");
  });
  std::sort(runs.begin(), runs.end(), [](const RunResult& a, const RunResult& b) {
    return std::pair(a.pipeline, a.sequence) < std::pair(b.pipeline, b.sequence);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file(out_dir / "results.csv", results_csv(ex, runs));
  write_file(out_dir / "results.json", results_json(ex, runs, wall, threads));
  write_file(out_dir / "results.md", results_markdown(ex, runs, wall, threads));
  std::fprintf(stderr, "rave experiment: %zu runs in %.1f s -> %s/results.{csv,json,md}\n", runs.size(), wall,
               out_dir.c_str());

  if (args.flag("--plots")) {
    const std::filesystem::path script = find_plot_script(ex.file);
    if (script.empty()) {
      throw InputError("--plots: expected tools/plot_experiment.py beside the build or install (or "
                       "$RAVE_PLOT_SCRIPT), found none");
    }
    // The system interpreter carries Debian's python3-matplotlib; a python3 first on PATH (pyenv,
    // a venv) may not. $RAVE_PYTHON overrides.
    const char* python_env = std::getenv("RAVE_PYTHON");
    std::error_code exists_error;
    const std::string python = python_env != nullptr && *python_env != '\0' ? python_env
                               : std::filesystem::exists("/usr/bin/python3", exists_error) ? "/usr/bin/python3"
                                                                                            : "python3";
    const std::string command = shell_quote(python) + " " + shell_quote(script.string()) + " " +
                                shell_quote(out_dir.string());
    const int status = std::system(command.c_str());
    if (status != 0) {
      throw InputError("--plots: " + command + " failed (exit status " + std::to_string(status) +
                       "); it needs python3-matplotlib");
    }
  }
  return 0;
}

}  // namespace rave::cli
