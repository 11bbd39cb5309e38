#include "rave/config/toml_table.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "rave/error.hpp"

namespace rave {

namespace {

int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

std::string join(const std::set<std::string, std::less<>>& names) {
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ", ") + name;
  return list;
}

}  // namespace

toml::table parse_toml(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) +
                     ": invalid TOML: " + std::string(e.description()));
  }
}

toml::table parse_toml_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_toml(std::move(text).str(), file.string());
}

std::string format_toml_number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s << value;
  return s.str();
}

std::string describe_toml(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "the string \"" + std::string(*node.value<std::string_view>()) + "\"";
    case toml::node_type::integer:
      return "the integer " + std::to_string(*node.value<int64_t>());
    case toml::node_type::floating_point:
      return "the number " + format_toml_number(*node.value<double>());
    case toml::node_type::boolean:
      return *node.value<bool>() ? "true" : "false";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

namespace {

std::optional<TomlScalar> scalar_of(const toml::node& node) {
  TomlScalar s;
  s.line = line_of(node);
  if (node.is_boolean()) {
    s.type = RAVE_VALUE_BOOL;
    s.int_value = *node.value<bool>() ? 1 : 0;
  } else if (node.is_integer()) {
    s.type = RAVE_VALUE_INT;
    s.int_value = *node.value<int64_t>();
  } else if (node.is_floating_point()) {
    s.type = RAVE_VALUE_DOUBLE;
    s.double_value = *node.value<double>();
  } else if (node.is_string()) {
    s.type = RAVE_VALUE_STRING;
    s.string_value = *node.value<std::string>();
  } else {
    return std::nullopt;
  }
  return s;
}

}  // namespace

TomlScalar parse_toml_scalar(std::string_view text, const std::string& what) {
  toml::table table;
  try {
    table = toml::parse("value = " + std::string(text));
  } catch (const toml::parse_error& e) {
    throw InputError(what + ": expected a TOML value, found '" + std::string(text) + "' (" +
                     std::string(e.description()) + ")");
  }
  const auto scalar = scalar_of(*table.get("value"));
  if (!scalar) {
    throw InputError(what + ": expected a boolean, number or string, found " +
                     describe_toml(*table.get("value")));
  }
  return *scalar;
}

TomlTable::TomlTable(const toml::table& root, std::string file)
    : TomlTable(&root, std::move(file), "", "", line_of(root)) {}

TomlTable::TomlTable(const toml::table* table, std::string file, std::string key_prefix,
                     std::string context, int line)
    : table_(table),
      file_(std::move(file)),
      key_prefix_(std::move(key_prefix)),
      context_(std::move(context)),
      line_(line) {}

const toml::node* TomlTable::node(std::string_view key) {
  asked_.emplace(key);
  return table_ == nullptr ? nullptr : table_->get(key);
}

TomlTable TomlTable::table(std::string_view key) {
  const toml::node* n = node(key);
  const std::string prefix = key_prefix_ + std::string(key) + ".";
  if (n == nullptr) return TomlTable(nullptr, file_, prefix, context_, line_);
  if (!n->is_table()) fail(*n, key, "a table [" + qualified(key) + "]", describe_toml(*n));
  return TomlTable(n->as_table(), file_, prefix, context_, line_of(*n));
}

std::vector<TomlTable> TomlTable::tables(std::string_view key, bool required) {
  const toml::node* n = node(key);
  std::vector<TomlTable> out;
  if (n == nullptr) {
    if (required) fail(key, "at least one [[" + std::string(key) + "]] table", "none");
    return out;
  }
  const toml::array* array = n->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    fail(*n, key, "[[" + std::string(key) + "]] tables", describe_toml(*n));
  }
  for (const toml::node& element : *array) {
    const std::string context = "[[" + std::string(key) + "]] " + std::to_string(out.size() + 1);
    out.push_back(
        TomlTable(element.as_table(), file_, "", context_ + context + ": ", line_of(element)));
  }
  return out;
}

std::optional<bool> TomlTable::boolean(std::string_view key) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_boolean()) fail(*n, key, "true or false", describe_toml(*n));
  return *n->value<bool>();
}

std::optional<double> TomlTable::number(std::string_view key, const NumberRange& range) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  std::optional<double> v;
  if (n->is_floating_point()) v = *n->value<double>();
  if (n->is_integer()) v = static_cast<double>(*n->value<int64_t>());
  if (!v) fail(*n, key, "a number", describe_toml(*n));
  const bool above = range.lo_open ? *v > range.lo : *v >= range.lo;
  if (!above || *v > range.hi || std::isnan(*v)) {
    // Only the bounds there are: a key open at both ends refuses nan alone ("expected a number
    // >= -inf" said nothing).
    const bool has_lo = !(std::isinf(range.lo) && range.lo < 0 && !range.lo_open);
    const bool has_hi = !std::isinf(range.hi);
    std::string allowed = "a number";
    if (has_lo)
      allowed += std::string(range.lo_open ? " > " : " >= ") + format_toml_number(range.lo);
    if (has_hi)
      allowed += std::string(has_lo ? " and" : "") + " <= " + format_toml_number(range.hi);
    if (!has_lo && !has_hi) allowed += " (not nan)";
    fail(*n, key, allowed, describe_toml(*n));
  }
  return v;
}

std::optional<int64_t> TomlTable::integer(std::string_view key, int64_t lo, int64_t hi) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer()) fail(*n, key, "an integer", describe_toml(*n));
  const int64_t v = *n->value<int64_t>();
  if (v < lo || v > hi) {
    fail(*n, key, "an integer from " + std::to_string(lo) + " to " + std::to_string(hi),
         describe_toml(*n));
  }
  return v;
}

std::optional<uint64_t> TomlTable::unsigned_integer(std::string_view key) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer() || *n->value<int64_t>() < 0) {
    fail(*n, key, "a non-negative integer", describe_toml(*n));
  }
  return static_cast<uint64_t>(*n->value<int64_t>());
}

std::optional<std::string> TomlTable::string(std::string_view key) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_string()) fail(*n, key, "a string", describe_toml(*n));
  return std::string(*n->value<std::string_view>());
}

std::string TomlTable::require_string(std::string_view key) {
  auto value = string(key);
  if (!value) fail(key, "a string", "nothing");
  return *value;
}

std::optional<std::vector<std::string>> TomlTable::strings(std::string_view key) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  const toml::array* array = n->as_array();
  if (array == nullptr) fail(*n, key, "an array of strings", describe_toml(*n));
  std::vector<std::string> out;
  for (const toml::node& item : *array) {
    if (!item.is_string()) fail(item, key, "an array of strings", describe_toml(item));
    out.emplace_back(*item.value<std::string_view>());
  }
  return out;
}

std::optional<std::vector<double>> TomlTable::numbers(std::string_view key, std::size_t count) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  const std::string expected = "an array of " + std::to_string(count) + " finite numbers";
  const toml::array* array = n->as_array();
  if (array == nullptr || array->size() != count) {
    fail(*n, key, expected,
         array == nullptr ? describe_toml(*n)
                          : "an array of " + std::to_string(array->size()) + " values");
  }
  std::vector<double> out;
  for (const toml::node& item : *array) {
    const auto x = item.value<double>();
    if (!x || !std::isfinite(*x)) fail(item, key, expected, describe_toml(item));
    out.push_back(*x);
  }
  return out;
}

std::optional<TomlScalar> TomlTable::scalar(std::string_view key) {
  const toml::node* n = node(key);
  if (n == nullptr) return std::nullopt;
  auto s = scalar_of(*n);
  if (!s) fail(*n, key, "a boolean, number or string", describe_toml(*n));
  return s;
}

void TomlTable::read(std::string_view key, bool& value) {
  if (auto v = boolean(key)) value = *v;
}

void TomlTable::read(std::string_view key, double& value, const NumberRange& range) {
  if (auto v = number(key, range)) value = *v;
}

void TomlTable::read(std::string_view key, int& value, int lo, int hi) {
  if (auto v = integer(key, lo, hi)) value = static_cast<int>(*v);
}

void TomlTable::read(std::string_view key, uint64_t& value) {
  if (auto v = unsigned_integer(key)) value = *v;
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  if (table_ == nullptr) return out;
  for (auto&& [key, value] : *table_) out.emplace_back(key.str());
  return out;
}

void TomlTable::finish(std::string_view noun) const {
  if (table_ == nullptr) return;
  for (auto&& [key, value] : *table_) {
    if (asked_.count(key.str()) != 0) continue;
    throw InputError(file_ + ":" + std::to_string(key.source().begin.line) + ": " + context_ +
                     "unknown " + std::string(noun) + " '" + qualified(key.str()) +
                     "'; expected one of " + join(asked_));
  }
}

void TomlTable::fail(const toml::node& n, std::string_view key, const std::string& expected,
                     const std::string& found) const {
  throw InputError(where(&n) + "key '" + qualified(key) + "': expected " + expected + ", found " +
                   found);
}

void TomlTable::fail(std::string_view key, const std::string& expected,
                     const std::string& found) const {
  throw InputError(where() + "key '" + qualified(key) + "': expected " + expected + ", found " +
                   found);
}

std::string TomlTable::where(const toml::node* n) const {
  const int line = n != nullptr ? line_of(*n) : line_;
  return file_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + context_;
}

std::string TomlTable::qualified(std::string_view key) const {
  return key_prefix_ + std::string(key);
}

}  // namespace rave
