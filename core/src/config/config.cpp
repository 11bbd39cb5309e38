#include "rave/config.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "rave/error.hpp"

namespace rave {

namespace {

std::string format_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "the string \"" + std::string(*node.value<std::string_view>()) + "\"";
    case toml::node_type::integer: return "the integer " + std::to_string(*node.value<int64_t>());
    case toml::node_type::floating_point: return "the number " + format_number(*node.value<double>());
    case toml::node_type::boolean: return *node.value<bool>() ? "true" : "false";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date or time";
  }
}

// Typed, range-checked reads of one TOML table that remember which keys were read, so that the
// rest can be refused as unknown.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string path, std::string file)
      : table_(table), path_(std::move(path)), file_(std::move(file)) {}

  void read(const char* key, double& value, double lo = -kInfinity, double hi = kInfinity,
            bool lo_open = false) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    std::optional<double> v;
    if (node->is_floating_point()) v = *node->value<double>();
    if (node->is_integer()) v = static_cast<double>(*node->value<int64_t>());
    if (!v) fail(*node, key, "a number", describe(*node));
    const bool ok = (lo_open ? *v > lo : *v >= lo) && *v <= hi && !std::isnan(*v);
    if (!ok) {
      std::string allowed = std::string(lo_open ? "> " : ">= ") + format_number(lo);
      if (!std::isinf(hi)) allowed += " and <= " + format_number(hi);
      fail(*node, key, "a number " + allowed, describe(*node));
    }
    value = *v;
  }

  void read(const char* key, int& value, int lo, int hi) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    if (!node->is_integer()) fail(*node, key, "an integer", describe(*node));
    const int64_t v = *node->value<int64_t>();
    if (v < lo || v > hi) {
      fail(*node, key, "an integer from " + std::to_string(lo) + " to " + std::to_string(hi),
           describe(*node));
    }
    value = static_cast<int>(v);
  }

  void read(const char* key, uint64_t& value) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    if (!node->is_integer() || *node->value<int64_t>() < 0) {
      fail(*node, key, "a non-negative integer", describe(*node));
    }
    value = static_cast<uint64_t>(*node->value<int64_t>());
  }

  void read(const char* key, bool& value) {
    const toml::node* node = find(key);
    if (node == nullptr) return;
    if (!node->is_boolean()) fail(*node, key, "true or false", describe(*node));
    value = *node->value<bool>();
  }

  const toml::node* find(const char* key) {
    read_keys_.insert(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }

  // Refuses every key that no read() asked for.
  void finish() const {
    if (table_ == nullptr) return;
    for (auto&& [key, node] : *table_) {
      if (read_keys_.count(std::string(key.str())) == 0) {
        std::string allowed;
        for (const std::string& k : read_keys_) allowed += (allowed.empty() ? "" : ", ") + k;
        throw InputError(file_ + ":" + std::to_string(key.source().begin.line) + ": unknown key '" +
                         qualified(key.str()) + "'; the keys of [" + path_ + "] are " + allowed);
      }
    }
  }

  [[noreturn]] void fail(const toml::node& node, std::string_view key, const std::string& expected,
                         const std::string& found) const {
    throw InputError(file_ + ":" + std::to_string(node.source().begin.line) + ": key '" +
                     qualified(key) + "': expected " + expected + ", found " + found);
  }

  std::string qualified(std::string_view key) const { return path_ + "." + std::string(key); }

 private:
  const toml::table* table_;
  std::string path_;
  std::string file_;
  std::set<std::string> read_keys_;
};

const toml::table* subtable(const toml::table& root, const char* name, const std::string& file) {
  const toml::node* node = root.get(name);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    throw InputError(file + ":" + std::to_string(node->source().begin.line) + ": '" + name +
                     "' must be a table [" + name + "], found " + describe(*node));
  }
  return node->as_table();
}

PluginSelection read_plugin(const toml::table& root, const char* name, const std::string& file,
                            PluginSelection selection) {
  const toml::table* table = subtable(root, name, file);
  if (table == nullptr) {
    throw InputError(file + ": missing table [" + std::string(name) + "] with a `plugin = \"...\"` key");
  }
  const toml::node* plugin = table->get("plugin");
  if (plugin == nullptr || !plugin->is_string()) {
    const int line = plugin ? static_cast<int>(plugin->source().begin.line)
                            : static_cast<int>(table->source().begin.line);
    throw InputError(file + ":" + std::to_string(line) + ": key '" + name +
                     ".plugin': expected the plugin id as a string, found " +
                     (plugin ? describe(*plugin) : std::string("nothing")));
  }
  selection.id = *plugin->value<std::string>();
  selection.line = static_cast<int>(plugin->source().begin.line);
  selection.options.clear();
  for (auto&& [key, node] : *table) {
    if (key.str() == "plugin") continue;
    PluginOption option;
    option.key = std::string(key.str());
    option.line = static_cast<int>(node.source().begin.line);
    if (node.is_boolean()) {
      option.type = RAVE_VALUE_BOOL;
      option.int_value = *node.value<bool>() ? 1 : 0;
    } else if (node.is_integer()) {
      option.type = RAVE_VALUE_INT;
      option.int_value = *node.value<int64_t>();
    } else if (node.is_floating_point()) {
      option.type = RAVE_VALUE_DOUBLE;
      option.double_value = *node.value<double>();
    } else if (node.is_string()) {
      option.type = RAVE_VALUE_STRING;
      option.string_value = *node.value<std::string>();
    } else {
      throw InputError(file + ":" + std::to_string(option.line) + ": key '" + name + "." +
                       option.key + "': expected a boolean, number or string, found " +
                       describe(node));
    }
    selection.options.push_back(std::move(option));
  }
  return selection;
}

}  // namespace

Config parse_config(const std::string& text, const std::filesystem::path& name) {
  const std::string file = name.string();
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ": invalid TOML: " +
                     std::string(e.description()));
  }
  Config config;
  config.file = name;
  PipelineOptions& p = config.pipeline;

  TableReader top(&root, "", file);
  for (const char* t : {"pipeline", "gate", "zero_velocity", "rejector", "solver", "filter"}) {
    top.find(t);
  }
  for (auto&& [key, node] : root) {
    (void)node;
    const std::string k(key.str());
    if (k != "pipeline" && k != "gate" && k != "zero_velocity" && k != "rejector" &&
        k != "solver" && k != "filter") {
      throw InputError(file + ":" + std::to_string(key.source().begin.line) + ": unknown table '" +
                       k + "'; the tables are pipeline, gate, zero_velocity, rejector, solver, filter");
    }
  }

  TableReader pipeline(subtable(root, "pipeline", file), "pipeline", file);
  if (const toml::node* d = pipeline.find("dimensions")) {
    if (d->is_string() && *d->value<std::string_view>() == "auto") {
      p.dimensions = 0;
    } else if (d->is_integer() && (*d->value<int64_t>() == 2 || *d->value<int64_t>() == 3)) {
      p.dimensions = static_cast<int>(*d->value<int64_t>());
    } else {
      pipeline.fail(*d, "dimensions", "\"auto\", 2 or 3", describe(*d));
    }
  }
  pipeline.read("max_condition_number", p.max_condition_number, 1.0);
  pipeline.read("seed", p.seed);
  if (const toml::node* paths = pipeline.find("plugin_path")) {
    const toml::array* array = paths->as_array();
    if (array == nullptr) pipeline.fail(*paths, "plugin_path", "an array of paths", describe(*paths));
    for (const toml::node& entry : *array) {
      if (!entry.is_string()) pipeline.fail(entry, "plugin_path", "a path string", describe(entry));
      std::filesystem::path path(*entry.value<std::string>());
      if (path.is_relative()) path = name.parent_path() / path;
      config.plugin_path.push_back(path);
    }
  }
  pipeline.finish();

  TableReader gate(subtable(root, "gate", file), "gate", file);
  gate.read("min_range", p.gate.min_range, 0.0);
  gate.read("max_range", p.gate.max_range, 0.0, kInfinity, true);
  gate.read("max_azimuth_deg", p.gate.max_azimuth_deg, 0.0, 180.0, true);
  gate.read("max_elevation_deg", p.gate.max_elevation_deg, 0.0, 90.0, true);
  gate.read("min_snr", p.gate.min_snr);
  gate.finish();
  if (p.gate.max_range <= p.gate.min_range) {
    throw InputError(file + ": key 'gate.max_range': expected a value above gate.min_range (" +
                     format_number(p.gate.min_range) + "), found " + format_number(p.gate.max_range));
  }

  TableReader zero(subtable(root, "zero_velocity", file), "zero_velocity", file);
  zero.read("enabled", p.zero_velocity.enabled);
  zero.read("max_median_doppler", p.zero_velocity.max_median_doppler, 0.0, kInfinity, true);
  zero.read("max_moving_fraction", p.zero_velocity.max_moving_fraction, 0.0, 1.0);
  zero.read("sigma", p.zero_velocity.sigma, 0.0, kInfinity, true);
  zero.read("max_prior_speed", p.zero_velocity.max_prior_speed, 0.0, kInfinity, true);
  zero.finish();

  TableReader filter(subtable(root, "filter", file), "filter", file);
  filter.read("enabled", p.filter.enabled);
  filter.read("window", p.filter.window, 1, 1000);
  filter.read("max_norm_deviation", p.filter.max_norm_deviation, 0.0, kInfinity, true);
  filter.read("max_acceleration", p.filter.max_acceleration, 0.0, kInfinity, true);
  filter.finish();

  p.rejector = read_plugin(root, "rejector", file, p.rejector);
  p.solver = read_plugin(root, "solver", file, p.solver);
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
