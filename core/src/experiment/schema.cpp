#include "rave/experiment/schema.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <numbers>
#include <system_error>

#include "../config/config_document.hpp"
#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"
#include "rave/io/sequence_pattern.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/rig.hpp"
#include "rave/sdk/random.hpp"
#include "sweep.hpp"

namespace rave::experiment {

namespace {

// A data set spec (radarscenes:..., nuscenes:...) or synthetic:NAME names no file of its own.
bool is_source_spec(const std::string& path) {
  return io::is_synthetic_spec(path) || path.starts_with("radarscenes:") ||
         path.starts_with("nuscenes:");
}

std::filesystem::path relative_to(const std::filesystem::path& base, const std::string& path) {
  if (is_source_spec(path)) return path;
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : (base / p).lexically_normal();
}

void require_unique(TomlTable& table, const std::vector<std::string>& names,
                    const std::string& name) {
  if (std::find(names.begin(), names.end(), name) != names.end()) {
    table.fail("name", "a unique name", "'" + name + "' twice");
  }
}

using Groups = std::map<std::string, std::vector<std::size_t>>;  // a sweep's name -> its pipelines

// Indices of `wanted` in `names`, a group's name standing for its members; a name not there is an
// error naming the key.
std::vector<std::size_t> indices_of(TomlTable& table, std::string_view key,
                                    const std::vector<std::string>& names,
                                    const Groups& groups = {}) {
  std::vector<std::size_t> out;
  for (const std::string& name : table.strings(key).value_or(names)) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it != names.end()) {
      out.push_back(static_cast<std::size_t>(it - names.begin()));
      continue;
    }
    if (const auto group = groups.find(name); group != groups.end()) {
      out.insert(out.end(), group->second.begin(), group->second.end());
      continue;
    }
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    for (const auto& [n, members] : groups) list += (list.empty() ? "" : ", ") + n;
    table.fail(key, "names from " + list, "'" + name + "'");
  }
  return out;
}

constexpr int kMaxSeeds = 10000;

// The keys [[pipeline]] and [[sweep]] share.
struct PipelineKeys {
  std::string name, label, config;
  std::optional<bool> filter, zero_velocity;
  std::optional<int64_t> seeds;
};

PipelineKeys read_pipeline_keys(TomlTable& table) {
  PipelineKeys k;
  k.name = table.require_string("name");
  k.label = table.string("label").value_or(k.name);
  k.config = table.require_string("config");
  k.filter = table.boolean("filter");
  k.zero_velocity = table.boolean("zero_velocity");
  k.seeds = table.integer("seeds", 1, kMaxSeeds);
  return k;
}

// The pipeline config the keys name; a missing one is an error at its key, not only "cannot open"
// with the path.
std::filesystem::path config_path(TomlTable& table, const std::filesystem::path& base,
                                  const PipelineKeys& keys) {
  const std::filesystem::path config = relative_to(base, keys.config);
  std::error_code error;
  if (!std::filesystem::exists(config, error)) {
    table.fail("config", "a pipeline config (relative to the experiment file)",
               "none at " + config.string());
  }
  return config;
}

void apply_switches(const PipelineKeys& keys, Config& config) {
  if (keys.filter) config.pipeline.filter.enabled = *keys.filter;
  if (keys.zero_velocity) config.pipeline.zero_velocity.enabled = *keys.zero_velocity;
}

PipelineSpec read_pipeline(TomlTable& table, const std::filesystem::path& base) {
  const PipelineKeys keys = read_pipeline_keys(table);
  table.finish();
  PipelineSpec p;
  p.name = keys.name;
  p.label = keys.label;
  p.config = load_config(config_path(table, base, keys));
  apply_switches(keys, p.config);
  p.seeds = static_cast<int>(keys.seeds.value_or(0));  // 0: the experiment's, set later
  return p;
}

// Roll, pitch, yaw [deg] -> R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond rotation_from_rpy_deg(const std::vector<double>& rpy) {
  const Eigen::Vector3d a = Eigen::Vector3d(rpy[0], rpy[1], rpy[2]) * (std::numbers::pi / 180.0);
  return Eigen::Quaterniond(Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()));
}

std::string with_data_root(std::string text, const std::filesystem::path& data_root) {
  static constexpr std::string_view kKey = "{data_root}";
  for (std::size_t at = text.find(kKey); at != std::string::npos; at = text.find(kKey, at)) {
    text.replace(at, kKey.size(), data_root.string());
    at += data_root.string().size();
  }
  return text;
}

// A file path of the experiment: {data_root} filled in, then relative to the experiment file.
std::filesystem::path path_of(const std::filesystem::path& base, const std::string& text,
                              const std::filesystem::path& data_root) {
  return relative_to(base, with_data_root(text, data_root));
}

SequenceSpec read_sequence(TomlTable& table, const std::filesystem::path& base,
                           const std::filesystem::path& data_root) {
  SequenceSpec s;
  s.name = table.require_string("name");
  s.path = path_of(base, table.require_string("path"), data_root);
  if (auto truth = table.string("truth")) s.options.truth = relative_to(base, *truth);
  s.options.topic = table.string("topic").value_or("");
  s.options.fields = table.string("fields").value_or("");
  s.options.truth_topic = table.string("truth_topic").value_or("");
  if (auto t = table.numbers("radar_translation", 3)) {
    s.options.radar_translation = Eigen::Vector3d((*t)[0], (*t)[1], (*t)[2]);
  }
  if (auto rpy = table.numbers("radar_rpy_deg", 3)) {
    s.options.radar_rotation = rotation_from_rpy_deg(*rpy);
  }
  table.finish();
  return s;
}

// [[sequence]] pattern = "...": one SequenceSpec per match, named "<name>/<match>" (or the match's
// own name without `name`).
std::vector<SequenceSpec> read_sequence_pattern(TomlTable& table,
                                                const std::filesystem::path& data_root) {
  const std::string raw = table.require_string("pattern");
  if (data_root.empty() && raw.find("{data_root}") != std::string::npos) {
    table.fail("pattern", "a data root for {data_root} (--data-root or [experiment] data_root)",
               "none");
  }
  const std::string pattern = with_data_root(raw, data_root);
  const std::string prefix = table.string("name").value_or("");
  std::vector<SequenceSpec> out;
  for (const io::ExpandedSequence& match : io::expand_sequence_pattern(pattern)) {
    SequenceSpec s;
    s.name = prefix.empty() ? match.name : prefix + "/" + match.name;
    s.path = match.source;
    out.push_back(std::move(s));
  }
  table.finish();
  return out;
}

// A pipeline named by `key` (a single name, not a sweep's); nullopt when the key is absent.
std::optional<std::size_t> pipeline_of(TomlTable& table, std::string_view key,
                                       const std::vector<std::string>& names) {
  const auto name = table.string(key);
  if (!name) return std::nullopt;
  const auto it = std::find(names.begin(), names.end(), *name);
  if (it == names.end()) table.fail(key, "the name of a pipeline", "'" + *name + "'");
  return static_cast<std::size_t>(it - names.begin());
}

std::vector<TableSpec> read_tables(TomlTable& root, const std::vector<std::string>& pipelines,
                                   const Groups& sweeps, const std::vector<std::string>& sequences,
                                   std::optional<std::size_t> baseline) {
  std::vector<TableSpec> out;
  for (TomlTable& table : root.tables("table")) {
    TableSpec t;
    t.name = table.require_string("name");
    t.title = table.string("title").value_or(t.name);
    t.pipelines = indices_of(table, "pipelines", pipelines, sweeps);
    t.sequences = indices_of(table, "sequences", sequences);
    t.baseline = pipeline_of(table, "baseline", pipelines);
    if (!t.baseline && baseline &&
        std::find(t.pipelines.begin(), t.pipelines.end(), *baseline) != t.pipelines.end()) {
      t.baseline = baseline;  // the experiment's, for the tables that show it
    }
    if (t.baseline &&
        std::find(t.pipelines.begin(), t.pipelines.end(), *t.baseline) == t.pipelines.end()) {
      table.fail("baseline", "one of the table's pipelines", "'" + pipelines[*t.baseline] + "'");
    }
    table.finish();
    out.push_back(std::move(t));
  }
  if (out.empty()) {
    TableSpec all{"all", "All pipelines", {}, {}, baseline};
    for (std::size_t i = 0; i < pipelines.size(); ++i) all.pipelines.push_back(i);
    for (std::size_t i = 0; i < sequences.size(); ++i) all.sequences.push_back(i);
    out.push_back(std::move(all));
  }
  return out;
}

// [experiment]; the baseline is resolved once the pipelines are known.
struct Settings {
  std::optional<int64_t> seeds;
  std::optional<uint64_t> seed;
  std::optional<double> catastrophic_bound;
  std::filesystem::path data_root;
};

Settings read_settings(TomlTable& root, Experiment& ex, const std::filesystem::path& base,
                       std::filesystem::path data_root, std::optional<std::string>& baseline) {
  TomlTable settings = root.table("experiment");
  settings.read("threads", ex.threads, 1, 256);
  settings.read("isolate", ex.isolate);
  settings.read("cell_timeout_s", ex.cell_timeout_s, {0.0, 7 * 24 * 3600.0});
  ex.isolate = ex.isolate || ex.cell_timeout_s > 0.0;
  Settings s;
  if (auto root_key = settings.string("data_root"); root_key && data_root.empty()) {
    data_root = relative_to(base, *root_key);
  }
  // Absolute, so that a `path` made from it is not taken relative to the file a second time.
  s.data_root = data_root.empty() ? data_root : std::filesystem::absolute(data_root);
  s.seeds = settings.integer("seeds", 1, kMaxSeeds);
  s.seed = settings.unsigned_integer("seed");
  s.catastrophic_bound = settings.number("catastrophic_bound", {0.0, kInfinity, true});
  baseline = settings.string("baseline");
  settings.finish();
  return s;
}

// [[pipeline]]s, then [[sweep]]s (each a group of pipelines under its name).
void read_pipelines(TomlTable& root, Experiment& ex, const std::filesystem::path& base,
                    std::vector<std::string>& names, Groups& sweeps) {
  for (TomlTable& table : root.tables("pipeline", root.node("sweep") == nullptr)) {
    if (auto name = table.string("name")) require_unique(table, names, *name);
    ex.pipelines.push_back(read_pipeline(table, base));
    names.push_back(ex.pipelines.back().name);
  }
  for (TomlTable& table : root.tables("sweep")) {
    const PipelineKeys keys = read_pipeline_keys(table);
    require_unique(table, names, keys.name);
    if (sweeps.count(keys.name) != 0) require_unique(table, {keys.name}, keys.name);
    PipelineSpec shared;
    shared.name = keys.name;
    shared.label = keys.label;
    shared.seeds = static_cast<int>(keys.seeds.value_or(0));
    std::vector<PipelineSpec> specs = expand_sweep(table, shared, config_path(table, base, keys));
    table.finish();
    std::vector<std::size_t>& group = sweeps[keys.name];
    for (PipelineSpec& p : specs) {
      apply_switches(keys, p.config);
      require_unique(table, names, p.name);
      for (const SweepValue& v : p.sweep_values) {
        const auto& all = ex.sweep_keys;
        if (std::find(all.begin(), all.end(), v.key) == all.end()) ex.sweep_keys.push_back(v.key);
      }
      group.push_back(ex.pipelines.size());
      names.push_back(p.name);
      ex.pipelines.push_back(std::move(p));
    }
  }
}

void read_sequences(TomlTable& root, Experiment& ex, Sequences sequences,
                    const std::filesystem::path& base, const std::filesystem::path& data_root,
                    std::vector<std::string>& names) {
  const bool required = sequences == Sequences::required && root.node("rig") == nullptr;
  for (TomlTable& table : root.tables("sequence", required)) {
    std::vector<SequenceSpec> specs;
    if (table.node("pattern") != nullptr) {
      specs = read_sequence_pattern(table, data_root);
    } else {
      specs.push_back(read_sequence(table, base, data_root));
    }
    for (SequenceSpec& spec : specs) {
      require_unique(table, names, spec.name);
      names.push_back(spec.name);
      ex.sequences.push_back(std::move(spec));
    }
  }
}

void read_rigs(TomlTable& root, Experiment& ex, const std::filesystem::path& base,
               const std::filesystem::path& data_root) {
  std::vector<std::string> names;
  for (TomlTable& table : root.tables("rig")) {
    RigSpec r;
    r.name = table.require_string("name");
    require_unique(table, names, r.name);
    names.push_back(r.name);
    r.rig = path_of(base, table.require_string("path"), data_root);
    r.truth = path_of(base, table.require_string("truth"), data_root);
    if (auto gyro = table.string("gyro")) r.gyro = path_of(base, *gyro, data_root);
    table.read("time_offset", r.time_offset, {-kMaxTimeOffset, kMaxTimeOffset});
    table.finish();
    ex.rigs.push_back(std::move(r));
  }
}

void read_odometry(TomlTable& root, Experiment& ex, const std::vector<std::string>& pipelines,
                   const Groups& sweeps) {
  if (root.node("odometry") != nullptr && ex.rigs.empty()) {
    root.fail("odometry", "[[rig]] tables for the odometry table to run on", "none");
  }
  TomlTable table = root.table("odometry");
  ex.odometry.pipelines = indices_of(table, "pipelines", pipelines, sweeps);
  if (const toml::node* fusion = table.node("fusion")) {
    const auto names = fusion->is_string() ? std::vector<std::string>{*table.string("fusion")}
                                           : *table.strings("fusion");
    ex.odometry.fusions.clear();
    for (const std::string& name : names) {
      const auto method = motion::fusion_method_named(name);
      if (!method) table.fail(*fusion, "fusion", motion::kFusionMethods, "'" + name + "'");
      auto& chosen = ex.odometry.fusions;
      if (std::find(chosen.begin(), chosen.end(), *method) != chosen.end()) {
        table.fail(*fusion, "fusion", "each method once", "'" + name + "' twice");
      }
      chosen.push_back(*method);
    }
    if (ex.odometry.fusions.empty()) table.fail(*fusion, "fusion", "at least one method", "[]");
  }
  table.read("single_radars", ex.odometry.single_radars);
  table.read("calibrate_yaw", ex.odometry.calibrate_yaw);
  table.read("unaided", ex.odometry.unaided);
  table.read("identify_noise", ex.odometry.identify_noise);
  table.read("truth_yaw", ex.odometry.truth_yaw);
  table.finish();
}

// Seeds: a pipeline's own `seeds`, else the experiment's, else 1.
void resolve_seeds(Experiment& ex, const Settings& s, bool any_sweep, bool baseline) {
  ex.seeded = s.seeds.has_value();
  for (PipelineSpec& p : ex.pipelines) ex.seeded = ex.seeded || p.seeds > 0;
  for (PipelineSpec& p : ex.pipelines) {
    if (p.seeds == 0) p.seeds = static_cast<int>(s.seeds.value_or(1));
  }
  ex.seed = s.seed.value_or(1);
  if (s.catastrophic_bound) ex.catastrophic_bound = *s.catastrophic_bound;
  ex.statistics = ex.seeded || any_sweep || baseline || s.catastrophic_bound.has_value();
}

Experiment from_document(const toml::table& document, const std::filesystem::path& file,
                         Sequences sequences, std::filesystem::path data_root) {
  TomlTable root(document, file.string());
  for (const char* table :
       {"experiment", "pipeline", "sweep", "sequence", "table", "plots", "rig", "odometry"}) {
    root.node(table);
  }
  root.finish("table");
  Experiment ex;
  ex.file = file;
  const std::filesystem::path base = file.parent_path();
  std::optional<std::string> baseline_name;
  const Settings settings = read_settings(root, ex, base, std::move(data_root), baseline_name);

  std::vector<std::string> pipeline_names, sequence_names;
  Groups sweeps;
  read_pipelines(root, ex, base, pipeline_names, sweeps);
  read_sequences(root, ex, sequences, base, settings.data_root, sequence_names);
  read_rigs(root, ex, base, settings.data_root);
  read_odometry(root, ex, pipeline_names, sweeps);
  std::optional<std::size_t> baseline;
  if (baseline_name) {
    TomlTable experiment = root.table("experiment");
    baseline = pipeline_of(experiment, "baseline", pipeline_names);
  }
  ex.tables = read_tables(root, pipeline_names, sweeps, sequence_names, baseline);
  resolve_seeds(ex, settings, !sweeps.empty(),
                baseline.has_value() ||
                    std::any_of(ex.tables.begin(), ex.tables.end(),
                                [](const TableSpec& t) { return t.baseline.has_value(); }));

  TomlTable plots = root.table("plots");
  if (plots.node("pipelines") != nullptr) {
    for (std::size_t p : indices_of(plots, "pipelines", pipeline_names, sweeps)) {
      ex.plot_pipelines.push_back(pipeline_names[p]);
    }
  }
  plots.finish();
  return ex;
}

}  // namespace

Experiment parse_experiment(const std::string& text, const std::filesystem::path& file,
                            Sequences sequences, const std::filesystem::path& data_root) {
  return from_document(parse_toml(text, file.string()), file, sequences, data_root);
}

Experiment load_experiment(const std::filesystem::path& file, Sequences sequences,
                           const std::filesystem::path& data_root) {
  return from_document(parse_toml_file(file), file, sequences, data_root);
}

void use_only_sequence(Experiment& experiment, SequenceSpec sequence) {
  experiment.sequences.assign(1, std::move(sequence));
  for (TableSpec& table : experiment.tables) table.sequences.assign(1, 0);
}

uint64_t run_seed(const Experiment& experiment, std::size_t seed_index) {
  return sdk::derive_seed(experiment.seed, seed_index);
}

void check_pipeline(const PipelineSpec& p, const PluginRegistry& registry) {
  try {
    const Pipeline check(p.config, registry);
  } catch (const InputError& e) {
    if (p.origin.empty()) throw;
    throw InputError(p.origin + "pipeline '" + p.name +
                     "': " + without_line_zero(e.what(), p.config.file));
  }
}

void check_pipelines(const Experiment& experiment, const PluginRegistry& registry) {
  for (const PipelineSpec& p : experiment.pipelines) check_pipeline(p, registry);
}

std::string file_name(std::string name) {
  for (char& c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  }
  return name;
}

}  // namespace rave::experiment
