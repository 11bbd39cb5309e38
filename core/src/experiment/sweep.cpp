// A [[sweep]] expanded into one pipeline per combination of values (sweep.hpp).
#include "sweep.hpp"

#include <algorithm>
#include <array>
#include <tuple>

#include "../config/config_document.hpp"
#include "rave/error.hpp"

namespace rave::experiment {

std::string without_line_zero(const std::string& message, const std::filesystem::path& file) {
  std::string text = message;
  const std::string zero = file.string() + ":0:";
  if (const std::size_t at = text.find(zero); at != std::string::npos) {
    text.replace(at, zero.size(), file.string() + ":");
  }
  return text;
}

namespace {

constexpr std::array<std::string_view, 6> kConfigTables = {"filter",   "gate",   "pipeline",
                                                           "rejector", "solver", "zero_velocity"};

struct SweptKey {
  std::string key;  // "rejector.inlier_threshold"
  const toml::array* values = nullptr;
  const toml::node* node = nullptr;  // the list, for its line
};

void collect_keys(const TomlTable& sweep, const toml::table& table, const std::string& prefix,
                  std::vector<SweptKey>& out) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix + std::string(name.str());
    if (const toml::table* nested = node.as_table()) {  // rejector.x = [...] is [rejector] x
      collect_keys(sweep, *nested, key + ".", out);
      continue;
    }
    const toml::array* values = node.as_array();
    if (values == nullptr || values->empty()) {
      sweep.fail(node, "values." + key, "a non-empty list of values", describe_toml(node));
    }
    for (const toml::node& value : *values) {
      if (!(value.is_boolean() || value.is_integer() || value.is_floating_point() ||
            value.is_string())) {
        sweep.fail(value, "values." + key, "a boolean, number or string", describe_toml(value));
      }
    }
    out.push_back({key, values, &node});
  }
}

void check_key_names_config_table(const TomlTable& sweep, const SweptKey& k) {
  const std::size_t dot = k.key.find('.');
  const bool table_dot_key =
      dot != std::string::npos && dot > 0 && k.key.find('.', dot + 1) == std::string::npos;
  const std::string table = table_dot_key ? k.key.substr(0, dot) : "";
  if (std::find(kConfigTables.begin(), kConfigTables.end(), table) == kConfigTables.end()) {
    sweep.fail(*k.node, "values." + k.key,
               "a config key TABLE.KEY, TABLE one of filter, gate, pipeline, rejector, solver, "
               "zero_velocity",
               "'" + k.key + "'");
  }
}

// The swept keys in the file's order (toml++ keeps a table's keys sorted by name).
std::vector<SweptKey> read_swept_keys(TomlTable& sweep) {
  const std::string expected = "a table of config keys, each with a list of values";
  const toml::node* values = sweep.node("values");
  if (values == nullptr) sweep.fail("values", expected, "nothing");
  if (values->as_table() == nullptr)
    sweep.fail(*values, "values", expected, describe_toml(*values));
  std::vector<SweptKey> keys;
  collect_keys(sweep, *values->as_table(), "", keys);
  if (keys.empty()) sweep.fail(*values, "values", expected, "an empty table");
  std::sort(keys.begin(), keys.end(), [](const SweptKey& a, const SweptKey& b) {
    const toml::source_position &x = a.node->source().begin, &y = b.node->source().begin;
    return std::tie(x.line, x.column) < std::tie(y.line, y.column);
  });
  for (const SweptKey& k : keys) check_key_names_config_table(sweep, k);
  return keys;
}

// Per combination, the index of each key's value.
std::vector<std::vector<std::size_t>> combinations(TomlTable& sweep,
                                                   const std::vector<SweptKey>& keys) {
  const toml::node* mode = sweep.node("mode");
  const std::string name = mode != nullptr ? mode->value<std::string>().value_or("") : "grid";
  std::vector<std::vector<std::size_t>> out;
  if (name == "zip") {
    const std::size_t n = keys.front().values->size();
    for (const SweptKey& k : keys) {
      if (k.values->size() != n) {
        sweep.fail(
            *k.node, "values." + k.key,
            std::to_string(n) + " values, as many as '" + keys.front().key + "' (mode = \"zip\")",
            std::to_string(k.values->size()));
      }
    }
    for (std::size_t i = 0; i < n; ++i) out.emplace_back(keys.size(), i);
    return out;
  }
  if (name != "grid") sweep.fail(*mode, "mode", "\"grid\" or \"zip\"", describe_toml(*mode));
  std::vector<std::size_t> at(keys.size(), 0);
  for (;;) {  // an odometer, the last key turning fastest
    out.push_back(at);
    std::size_t k = keys.size();
    while (k > 0 && ++at[k - 1] == keys[k - 1].values->size()) at[--k] = 0;
    if (k == 0) return out;
  }
}

std::string value_text(const toml::node& value) {
  if (const auto b = value.value_exact<bool>()) return *b ? "true" : "false";
  if (const auto i = value.value_exact<int64_t>()) return std::to_string(*i);
  if (const auto d = value.value_exact<double>()) return format_toml_number(*d);
  return value.value_exact<std::string>().value_or("");
}

// A key's last part for names, the whole key where two swept keys end alike.
std::vector<std::string> short_names(const std::vector<SweptKey>& keys) {
  std::vector<std::string> out;
  for (const SweptKey& k : keys) out.push_back(k.key.substr(k.key.find('.') + 1));
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (std::count(out.begin(), out.end(), out[i]) > 1) {
      for (std::size_t j = i + 1; j < keys.size(); ++j) {
        if (out[j] == out[i]) out[j] = keys[j].key;
      }
      out[i] = keys[i].key;
    }
  }
  return out;
}

void set_key(const TomlTable& sweep, toml::table& document, const SweptKey& k,
             const toml::node& value) {
  const std::size_t dot = k.key.find('.');
  const std::string table = k.key.substr(0, dot), key = k.key.substr(dot + 1);
  if (!document.contains(table)) document.insert(table, toml::table{});
  toml::table* target = document.get(table)->as_table();
  if (target == nullptr) {
    sweep.fail(*k.node, "values." + k.key, "a [" + table + "] table in the pipeline config",
               describe_toml(*document.get(table)));
  }
  value.visit([&](const auto& v) { target->insert_or_assign(key, v); });
}

Config read_with(const toml::table& document, const std::filesystem::path& config_file,
                 const std::string& where) {
  try {
    return config_from_toml(document, config_file);
  } catch (const InputError& e) {
    throw InputError(where + without_line_zero(e.what(), config_file));
  }
}

}  // namespace

std::vector<PipelineSpec> expand_sweep(TomlTable& sweep, const PipelineSpec& base,
                                       const std::filesystem::path& config_file) {
  const std::vector<SweptKey> keys = read_swept_keys(sweep);
  const auto combos = combinations(sweep, keys);
  const toml::table document = parse_toml_file(config_file);
  // Each value alone first, so that a bad one is blamed on its own line.
  for (const SweptKey& k : keys) {
    for (const toml::node& value : *k.values) {
      toml::table one = document;
      set_key(sweep, one, k, value);
      read_with(one, config_file,
                sweep.where(&value) + "key 'values." + k.key + "' = " + value_text(value) + ": ");
    }
  }
  const std::vector<std::string> names = short_names(keys);
  // A key with one value is the same in every combination: it is in the results, not the names
  // (unless no key varies).
  std::vector<bool> named(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) named[k] = keys[k].values->size() > 1;
  if (std::none_of(named.begin(), named.end(), [](bool b) { return b; }))
    named.assign(keys.size(), true);
  std::vector<PipelineSpec> out;
  for (const std::vector<std::size_t>& combo : combos) {
    PipelineSpec p = base;
    p.sweep = base.name;
    p.origin = sweep.where(sweep.node("values"));
    toml::table swept = document;
    std::string name_values, label_values;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const toml::node& value = *keys[k].values->get(combo[k]);
      set_key(sweep, swept, keys[k], value);
      p.sweep_values.push_back({keys[k].key, value_text(value)});
      if (!named[k]) continue;
      name_values += (name_values.empty() ? "" : ",") + names[k] + "=" + value_text(value);
      label_values += (label_values.empty() ? "" : ", ") + names[k] + "=" + value_text(value);
    }
    p.name = base.name + "[" + name_values + "]";
    p.label = base.label + " [" + label_values + "]";
    p.config = read_with(swept, config_file, p.origin + "pipeline '" + p.name + "': ");
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace rave::experiment
