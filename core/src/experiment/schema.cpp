#include "rave/experiment/schema.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <numbers>

#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"
#include "rave/io/sequence_pattern.hpp"
#include "rave/io/synthetic_source.hpp"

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

// Indices of `wanted` in `names`; a name not there is an error naming the key.
std::vector<std::size_t> indices_of(TomlTable& table, std::string_view key,
                                    const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  for (const std::string& name : table.strings(key).value_or(names)) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      table.fail(key, "names from " + list, "'" + name + "'");
    }
    out.push_back(static_cast<std::size_t>(it - names.begin()));
  }
  return out;
}

PipelineSpec read_pipeline(TomlTable& table, const std::filesystem::path& base) {
  PipelineSpec p;
  p.name = table.require_string("name");
  p.label = table.string("label").value_or(p.name);
  const std::string config = table.require_string("config");
  const auto filter = table.boolean("filter");
  const auto zero_velocity = table.boolean("zero_velocity");
  table.finish();
  p.config = load_config(relative_to(base, config));
  if (filter) p.config.pipeline.filter.enabled = *filter;
  if (zero_velocity) p.config.pipeline.zero_velocity.enabled = *zero_velocity;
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

SequenceSpec read_sequence(TomlTable& table, const std::filesystem::path& base,
                           const std::filesystem::path& data_root) {
  SequenceSpec s;
  s.name = table.require_string("name");
  s.path = relative_to(base, with_data_root(table.require_string("path"), data_root));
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

std::vector<TableSpec> read_tables(TomlTable& root, const std::vector<std::string>& pipelines,
                                   const std::vector<std::string>& sequences) {
  std::vector<TableSpec> out;
  for (TomlTable& table : root.tables("table")) {
    TableSpec t;
    t.name = table.require_string("name");
    t.title = table.string("title").value_or(t.name);
    t.pipelines = indices_of(table, "pipelines", pipelines);
    t.sequences = indices_of(table, "sequences", sequences);
    table.finish();
    out.push_back(std::move(t));
  }
  if (out.empty()) {
    TableSpec all{"all", "All pipelines", {}, {}};
    for (std::size_t i = 0; i < pipelines.size(); ++i) all.pipelines.push_back(i);
    for (std::size_t i = 0; i < sequences.size(); ++i) all.sequences.push_back(i);
    out.push_back(std::move(all));
  }
  return out;
}

Experiment from_document(const toml::table& document, const std::filesystem::path& file,
                         Sequences sequences, std::filesystem::path data_root) {
  TomlTable root(document, file.string());
  for (const char* table : {"experiment", "pipeline", "sequence", "table", "plots"}) {
    root.node(table);
  }
  root.finish("table");
  Experiment ex;
  ex.file = file;
  const std::filesystem::path base = file.parent_path();
  TomlTable settings = root.table("experiment");
  settings.read("threads", ex.threads, 1, 256);
  settings.read("isolate", ex.isolate);
  settings.read("cell_timeout_s", ex.cell_timeout_s, {0.0, 7 * 24 * 3600.0});
  ex.isolate = ex.isolate || ex.cell_timeout_s > 0.0;
  if (auto root_key = settings.string("data_root"); root_key && data_root.empty()) {
    data_root = relative_to(base, *root_key);
  }
  settings.finish();

  std::vector<std::string> pipeline_names, sequence_names;
  for (TomlTable& table : root.tables("pipeline", true)) {
    if (auto name = table.string("name")) require_unique(table, pipeline_names, *name);
    ex.pipelines.push_back(read_pipeline(table, base));
    pipeline_names.push_back(ex.pipelines.back().name);
  }
  for (TomlTable& table : root.tables("sequence", sequences == Sequences::required)) {
    std::vector<SequenceSpec> specs;
    if (table.node("pattern") != nullptr) {
      specs = read_sequence_pattern(table, data_root);
    } else {
      specs.push_back(read_sequence(table, base, data_root));
    }
    for (SequenceSpec& spec : specs) {
      require_unique(table, sequence_names, spec.name);
      sequence_names.push_back(spec.name);
      ex.sequences.push_back(std::move(spec));
    }
  }
  ex.tables = read_tables(root, pipeline_names, sequence_names);

  TomlTable plots = root.table("plots");
  if (plots.node("pipelines") != nullptr) {
    for (std::size_t p : indices_of(plots, "pipelines", pipeline_names)) {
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

std::string file_name(std::string name) {
  for (char& c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  }
  return name;
}

}  // namespace rave::experiment
