#include "rave/experiment/cell_store.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"
#include "rave/experiment/reports.hpp"
#include "rave/io/atomic_file.hpp"

namespace rave::experiment {

namespace {

constexpr const char* kCellFormat = "rave-cell 1";
constexpr const char* kShardFormat = "rave-shard 1";

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned char>(c));
      out += buffer;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

// 17 significant digits: read back, every double is the same bits.
std::string toml_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string toml_bool(bool b) { return b ? "true" : "false"; }

// Every figure of a CellResult that the tables read, declared once for writing and reading.
// A field added to CellResult (or EvalSummary, TimingSummary, InlierScore) for a table must be
// added here, or a resumed or merged run loses it.
struct Fields {
  std::vector<std::pair<const char*, std::size_t*>> counts;
  std::vector<std::pair<const char*, double*>> numbers;
  std::vector<std::pair<const char*, bool*>> flags;
  std::vector<std::pair<const char*, Eigen::Vector3d*>> vectors;
  std::vector<std::pair<const char*, std::vector<double>*>> lists;
};

Fields fields_of(CellResult& r) {
  EvalSummary& s = r.score;
  return {{{"scans", &r.scans},
           {"detections", &r.detections},
           {"truth_rows", &s.truth_rows},
           {"estimates_scored", &s.estimates},
           {"emitted", &s.emitted},
           {"ok", &s.ok},
           {"zero_velocity", &s.zero_velocity},
           {"rejected", &s.rejected},
           {"failed", &s.failed},
           {"scored", &s.scored},
           {"inlier_true_positives", &r.inliers.true_positives},
           {"inlier_false_positives", &r.inliers.false_positives},
           {"inlier_false_negatives", &r.inliers.false_negatives}},
          {{"coverage", &s.coverage},
           {"speed_rmse", &s.speed_rmse},
           {"median_us", &r.timing.median_us},
           {"p95_us", &r.timing.p95_us},
           {"mean_us", &r.timing.mean_us},
           {"wall_s", &r.wall_seconds},
           {"oracle_catastrophic_rate", &r.oracle_catastrophic_rate}},
          {{"has_truth", &r.has_truth},
           {"vz_observable", &s.errors.vz_observable},
           {"inlier_labelled", &r.inliers.labelled}},
          {{"rmse", &s.errors.rmse}, {"mae", &s.errors.mae}},
          {{"error_norms", &r.error_norms}}};
}

double read_double(TomlTable& table, const char* key) {
  const toml::node* n = table.node(key);
  if (n != nullptr && n->is_floating_point()) return *n->value<double>();
  if (n != nullptr && n->is_integer()) return static_cast<double>(*n->value<int64_t>());
  if (n == nullptr) table.fail(key, "a number", "nothing");
  table.fail(*n, key, "a number", describe_toml(*n));
}

std::vector<double> read_list(TomlTable& table, const char* key) {
  const toml::node* n = table.node(key);
  const toml::array* a = n != nullptr ? n->as_array() : nullptr;
  if (a == nullptr)
    table.fail(key, "an array of numbers", n != nullptr ? describe_toml(*n) : "nothing");
  std::vector<double> values;
  values.reserve(a->size());
  for (const toml::node& e : *a) {
    if (!e.is_number()) table.fail(e, key, "an array of numbers", describe_toml(e));
    values.push_back(e.is_integer() ? static_cast<double>(*e.value<int64_t>())
                                    : *e.value<double>());
  }
  return values;
}

Eigen::Vector3d read_vector(TomlTable& table, const char* key) {
  const toml::node* n = table.node(key);
  const toml::array* a = n != nullptr ? n->as_array() : nullptr;
  if (a == nullptr || a->size() != 3) {
    table.fail(key, "an array of 3 numbers", n != nullptr ? describe_toml(*n) : "nothing");
  }
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    const toml::node& e = *a->get(static_cast<std::size_t>(k));
    if (!e.is_number()) table.fail(e, key, "an array of 3 numbers", describe_toml(e));
    v(k) = e.is_integer() ? static_cast<double>(*e.value<int64_t>()) : *e.value<double>();
  }
  return v;
}

template <class T>
T required(TomlTable& table, const char* key, std::optional<T> value, const char* what) {
  if (!value) table.fail(key, what, "nothing");
  return *value;
}

CellOutcome outcome_of(TomlTable& table, const std::string& name) {
  for (CellOutcome o :
       {CellOutcome::ok, CellOutcome::failed, CellOutcome::crashed, CellOutcome::timeout}) {
    if (name == outcome_name(o)) return o;
  }
  table.fail("outcome", "ok, failed, crashed or timeout", "'" + name + "'");
}

std::string read_file_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string format_cell_record(const Experiment& experiment, const CellResult& result,
                               const std::string& hash) {
  CellResult copy = result;
  const Fields f = fields_of(copy);
  std::string text = "# rave experiment cell record (rave/experiment/cell_store.hpp)\n";
  text += "format = " + toml_string(kCellFormat) + "\nhash = " + toml_string(hash) + "\n";
  text += "pipeline = " + toml_string(experiment.pipelines[result.cell.pipeline].name) + "\n";
  text += "sequence = " + toml_string(experiment.sequences[result.cell.sequence].name) + "\n";
  text += "outcome = " + toml_string(outcome_name(result.outcome)) + "\n";
  text += "detail = " + toml_string(result.outcome_detail) + "\n";
  text += "estimates = " + toml_string(result.estimates_file) + "\n";
  for (const auto& [key, value] : f.counts)
    text += std::string(key) + " = " + std::to_string(*value) + "\n";
  for (const auto& [key, value] : f.numbers)
    text += std::string(key) + " = " + toml_number(*value) + "\n";
  for (const auto& [key, value] : f.flags)
    text += std::string(key) + " = " + toml_bool(*value) + "\n";
  for (const auto& [key, v] : f.vectors) {
    text += std::string(key) + " = [" + toml_number(v->x()) + ", " + toml_number(v->y()) + ", " +
            toml_number(v->z()) + "]\n";
  }
  for (const auto& [key, values] : f.lists) {
    text += std::string(key) + " = [";
    for (std::size_t i = 0; i < values->size(); ++i) {
      text += (i > 0 ? ", " : "") + toml_number((*values)[i]);
    }
    text += "]\n";
  }
  return text;
}

StoredCell parse_cell_record(const Experiment& experiment, const Cell& cell,
                             const std::string& text, const std::string& file) {
  const toml::table document = parse_toml(text, file);
  TomlTable table(document, file);
  const std::string format = table.require_string("format");
  if (format != kCellFormat) {
    table.fail("format", std::string("'") + kCellFormat + "'", "'" + format + "'");
  }
  StoredCell stored;
  stored.hash = table.require_string("hash");
  CellResult& r = stored.result;
  r.cell = cell;
  for (const char* key : {"pipeline", "sequence"}) {
    const std::string& expected = key[0] == 'p' ? experiment.pipelines[cell.pipeline].name
                                                : experiment.sequences[cell.sequence].name;
    const std::string found = table.require_string(key);
    if (found != expected) table.fail(key, "'" + expected + "'", "'" + found + "'");
  }
  r.outcome = outcome_of(table, table.require_string("outcome"));
  r.outcome_detail = table.string("detail").value_or("");
  r.estimates_file = table.string("estimates").value_or("");
  const Fields f = fields_of(r);
  for (const auto& [key, value] : f.counts) {
    *value = required(table, key, table.unsigned_integer(key), "a non-negative integer");
  }
  for (const auto& [key, value] : f.numbers) *value = read_double(table, key);
  for (const auto& [key, value] : f.flags)
    *value = required(table, key, table.boolean(key), "true or false");
  for (const auto& [key, value] : f.vectors) *value = read_vector(table, key);
  for (const auto& [key, values] : f.lists) *values = read_list(table, key);
  table.finish();
  return stored;
}

void CellStore::create_folders() const {
  io::make_output_folder(dir_);
  for (const char* sub : {"estimates", "truth", "cells"}) io::make_output_folder(dir_ / sub);
}

std::filesystem::path CellStore::record_file(const Experiment& experiment, const Cell& cell) const {
  return dir_ / "cells" / (cell_key(experiment, cell) + ".toml");
}

void CellStore::save(const Experiment& experiment, CellResult& result,
                     const std::string& hash) const {
  if (result.outcome == CellOutcome::ok) {
    write_file(dir_ / result.estimates_file, result.estimates_csv);
  }
  result.estimates_csv = {};  // written: do not hold every cell's estimates until the end
  write_file(record_file(experiment, result.cell), format_cell_record(experiment, result, hash));
}

std::optional<StoredCell> CellStore::load(const Experiment& experiment, const Cell& cell) const {
  const std::filesystem::path file = record_file(experiment, cell);
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) return std::nullopt;
  return parse_cell_record(experiment, cell, read_file_text(file), file.string());
}

Experiment ExperimentSource::load() const {
  const auto mode = one_sequence ? Sequences::optional : Sequences::required;
  Experiment experiment = load_experiment(file, mode, data_root);
  if (one_sequence) use_only_sequence(experiment, *one_sequence);
  return experiment;
}

namespace {

std::string format_source(const ExperimentSource& s) {
  std::string text = "\n[source]\nfile = " + toml_string(s.file.string()) +
                     "\nworking_dir = " + toml_string(s.working_dir.string()) +
                     "\ndata_root = " + toml_string(s.data_root.string()) + "\n";
  if (!s.one_sequence) return text;
  const SequenceSpec& q = *s.one_sequence;
  return text + "\n[source.scans]\npath = " + toml_string(q.path.string()) +
         "\nname = " + toml_string(q.name) + "\ntopic = " + toml_string(q.options.topic) +
         "\nfields = " + toml_string(q.options.fields) +
         "\ntruth = " + toml_string(q.options.truth.string()) +
         "\ntruth_topic = " + toml_string(q.options.truth_topic) + "\n";
}

ExperimentSource read_source(TomlTable& root) {
  TomlTable table = root.table("source");
  ExperimentSource s;
  s.file = table.require_string("file");
  s.working_dir = table.require_string("working_dir");
  s.data_root = table.string("data_root").value_or("");
  TomlTable scans = table.table("scans");
  if (scans.present()) {
    SequenceSpec q;
    q.path = scans.require_string("path");
    q.name = scans.require_string("name");
    q.options.topic = scans.string("topic").value_or("");
    q.options.fields = scans.string("fields").value_or("");
    q.options.truth = scans.string("truth").value_or("");
    q.options.truth_topic = scans.string("truth_topic").value_or("");
    scans.finish();
    s.one_sequence = std::move(q);
  }
  table.finish();
  return s;
}

}  // namespace

void CellStore::save_manifest(const ShardManifest& m) const {
  std::string text = "# rave experiment output folder (rave/experiment/cell_store.hpp)\n";
  text +=
      "format = " + toml_string(kShardFormat) + "\nfingerprint = " + toml_string(m.fingerprint) +
      "\nshard = " + toml_string(m.shard.text()) + "\nthreads = " + std::to_string(m.threads) +
      "\nwall_s = " + toml_number(m.wall_seconds) + "\ncomplete = " + toml_bool(m.complete) + "\n";
  text += format_source(m.source);
  for (const LoadedSequenceInfo& s : m.sequences) {
    text += "\n[[sequence]]\nindex = " + std::to_string(s.index) +
            "\nhas_truth = " + toml_bool(s.has_truth) + "\n";
  }
  write_file(dir_ / "shard.toml", text);
}

ShardManifest CellStore::load_manifest() const {
  const std::filesystem::path file = dir_ / "shard.toml";
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw InputError(dir_.string() +
                     ": expected an output folder of rave experiment (with shard.toml), found " +
                     (std::filesystem::exists(dir_, error) ? "no shard.toml" : "no such folder"));
  }
  const toml::table document = parse_toml_file(file);
  TomlTable root(document, file.string());
  const std::string format = root.require_string("format");
  if (format != kShardFormat) {
    root.fail("format", std::string("'") + kShardFormat + "'", "'" + format + "'");
  }
  ShardManifest m;
  m.fingerprint = root.require_string("fingerprint");
  m.shard = parse_shard(root.require_string("shard"), file.string() + ": shard");
  root.read("threads", m.threads, 1, 256);
  m.wall_seconds = read_double(root, "wall_s");
  m.complete = required(root, "complete", root.boolean("complete"), "true or false");
  m.source = read_source(root);
  for (TomlTable& s : root.tables("sequence")) {
    LoadedSequenceInfo info;
    info.index = required(s, "index", s.unsigned_integer("index"), "a non-negative integer");
    info.has_truth = required(s, "has_truth", s.boolean("has_truth"), "true or false");
    s.finish();
    m.sequences.push_back(info);
  }
  root.finish();
  return m;
}

}  // namespace rave::experiment
