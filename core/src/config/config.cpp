#include "rave/config.hpp"

#include <fstream>
#include <sstream>

#include "config_document.hpp"
#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"

namespace rave {

namespace {

// [rejector] / [solver]: the plugin id and its options, passed on typed; the plugin checks them.
PluginSelection read_plugin(TomlTable& root, const char* name, PluginSelection selection) {
  TomlTable table = root.table(name);
  if (!table.present()) {
    throw InputError(root.file() + ": missing table [" + std::string(name) +
                     "] with a `plugin = \"...\"` key");
  }
  const toml::node* plugin = table.node("plugin");
  if (plugin == nullptr || !plugin->is_string()) {
    const std::string expected = "the plugin id as a string";
    if (plugin == nullptr) table.fail("plugin", expected, "nothing");
    table.fail(*plugin, "plugin", expected, describe_toml(*plugin));
  }
  selection.id = *plugin->value<std::string>();
  selection.line = static_cast<int>(plugin->source().begin.line);
  selection.options.clear();
  for (const std::string& key : table.keys()) {
    if (key == "plugin") continue;
    const TomlScalar value = *table.scalar(key);
    selection.options.push_back(
        {key, value.type, value.int_value, value.double_value, value.string_value, value.line});
  }
  return selection;
}

int read_dimensions(TomlTable& pipeline, int dimensions) {
  const toml::node* d = pipeline.node("dimensions");
  if (d == nullptr) return dimensions;
  if (d->is_string() && *d->value<std::string_view>() == "auto") return 0;
  if (d->is_integer() && (*d->value<int64_t>() == 2 || *d->value<int64_t>() == 3)) {
    return static_cast<int>(*d->value<int64_t>());
  }
  pipeline.fail(*d, "dimensions", "\"auto\", 2 or 3", describe_toml(*d));
}

std::vector<std::filesystem::path> read_plugin_path(TomlTable& pipeline,
                                                    const std::filesystem::path& name) {
  std::vector<std::filesystem::path> out;
  const toml::node* paths = pipeline.node("plugin_path");
  if (paths == nullptr) return out;
  const toml::array* array = paths->as_array();
  if (array == nullptr) {
    pipeline.fail(*paths, "plugin_path", "an array of paths", describe_toml(*paths));
  }
  for (const toml::node& entry : *array) {
    if (!entry.is_string()) {
      pipeline.fail(entry, "plugin_path", "a path string", describe_toml(entry));
    }
    std::filesystem::path path(*entry.value<std::string>());
    if (path.is_relative()) path = name.parent_path() / path;
    out.push_back(path);
  }
  return out;
}

// A string key that names one of two choices ("a" or "b"); absent: `out` stays.
template <class Choice>
void read_choice(TomlTable& table, const char* key, Choice& out,
                 const std::pair<std::string_view, Choice> (&choices)[2]) {
  const toml::node* node = table.node(key);
  if (node == nullptr) return;
  const auto text = node->value<std::string_view>();
  for (const auto& [name, value] : choices) {
    if (text == name) {
      out = value;
      return;
    }
  }
  table.fail(
      *node, key,
      "\"" + std::string(choices[0].first) + "\" or \"" + std::string(choices[1].first) + "\"",
      describe_toml(*node));
}

void read_noise(TomlTable& root, NoiseOptions& noise) {
  constexpr NumberRange kNonNegative{0.0};
  TomlTable table = root.table("noise");
  table.read("enabled", noise.enabled);
  table.read("sigma_doppler", noise.sigma_doppler, {0.0, kInfinity, true});
  table.read("sigma_azimuth_deg", noise.sigma_azimuth_deg, kNonNegative);
  table.read("sigma_elevation_deg", noise.sigma_elevation_deg, kNonNegative);
  table.read("estimate", noise.estimate);
  table.read("memory_scans", noise.memory_scans, {1.0});
  table.read("min_scale", noise.min_scale, {0.0, 10.0});
  read_choice(table, "level", noise.level,
              {{"mean", NoiseLevel::mean}, {"median", NoiseLevel::median}});
  table.finish();
}

void read_selection(TomlTable& root, SelectionOptions& selection) {
  constexpr NumberRange kPositive{0.0, kInfinity, true};
  TomlTable table = root.table("selection");
  table.read("enabled", selection.enabled);
  table.read("modes", selection.modes, 1, 16);
  table.read("min_acceleration", selection.min_acceleration, kPositive);
  table.read("max_acceleration", selection.max_acceleration, kPositive);
  table.read("acceleration_gain", selection.acceleration_gain, kPositive);
  table.read("acceleration_window", selection.acceleration_window, 2, 1000);
  table.read("gate_chi2", selection.gate_chi2, {0.0});
  table.read("min_inliers", selection.min_inliers, 0, 100000);
  table.read("relock_scans", selection.relock_scans, 1, 1000);
  table.read("max_gap_s", selection.max_gap_s, kPositive);
  table.read("weak_mode_gate", selection.weak_mode_gate, {0.0, 1000.0});
  table.read("gate_min_acceleration", selection.gate_min_acceleration, {0.0, 1000.0});
  read_choice(table, "output", selection.output,
              {{"per_scan", OutputKind::per_scan}, {"filtered", OutputKind::filtered}});
  table.finish();
  if (selection.max_acceleration < selection.min_acceleration) {
    table.fail("max_acceleration", "a value >= selection.min_acceleration",
               format_toml_number(selection.max_acceleration));
  }
  if (selection.output == OutputKind::filtered && !selection.enabled) {
    table.fail("output", "\"per_scan\" unless selection.enabled = true", "\"filtered\"");
  }
}

}  // namespace

Config parse_config(const std::string& text, const std::filesystem::path& name) {
  return config_from_toml(parse_toml(text, name.string()), name);
}

Config config_from_toml(const toml::table& document, const std::filesystem::path& name) {
  Config config;
  config.file = name;
  PipelineOptions& p = config.pipeline;
  TomlTable root(document, name.string());
  for (const char* table : {"pipeline", "gate", "zero_velocity", "rejector", "solver", "filter",
                            "noise", "selection"}) {
    root.node(table);
  }
  root.finish("table");
  constexpr NumberRange kNonNegative{0.0};
  constexpr NumberRange kPositive{0.0, kInfinity, true};

  TomlTable pipeline = root.table("pipeline");
  p.dimensions = read_dimensions(pipeline, p.dimensions);
  pipeline.read("max_condition_number", p.max_condition_number, {1.0});
  pipeline.read("seed", p.seed);
  config.plugin_path = read_plugin_path(pipeline, name);
  pipeline.finish();

  TomlTable gate = root.table("gate");
  gate.read("min_range", p.gate.min_range, kNonNegative);
  gate.read("max_range", p.gate.max_range, kPositive);
  gate.read("max_azimuth_deg", p.gate.max_azimuth_deg, {0.0, 180.0, true});
  gate.read("max_elevation_deg", p.gate.max_elevation_deg, {0.0, 90.0, true});
  gate.read("min_snr", p.gate.min_snr);
  gate.finish();
  if (p.gate.max_range <= p.gate.min_range) {
    const std::string min_range = format_toml_number(p.gate.min_range);
    gate.fail("max_range", "a value above gate.min_range (" + min_range + ")",
              format_toml_number(p.gate.max_range));
  }

  TomlTable zero = root.table("zero_velocity");
  zero.read("enabled", p.zero_velocity.enabled);
  zero.read("max_median_doppler", p.zero_velocity.max_median_doppler, kPositive);
  zero.read("max_moving_fraction", p.zero_velocity.max_moving_fraction, {0.0, 1.0});
  zero.read("sigma", p.zero_velocity.sigma, kPositive);
  zero.read("max_prior_speed", p.zero_velocity.max_prior_speed, kPositive);
  zero.finish();

  TomlTable filter = root.table("filter");
  filter.read("enabled", p.filter.enabled);
  filter.read("window", p.filter.window, 1, 1000);
  filter.read("max_norm_deviation", p.filter.max_norm_deviation, kPositive);
  filter.read("max_acceleration", p.filter.max_acceleration, kPositive);
  filter.finish();

  read_noise(root, p.noise);
  read_selection(root, p.selection);
  p.rejector = read_plugin(root, "rejector", p.rejector);
  p.solver = read_plugin(root, "solver", p.solver);
  return config;
}

Config load_config(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config(std::move(text).str(), file);
}

}  // namespace rave
