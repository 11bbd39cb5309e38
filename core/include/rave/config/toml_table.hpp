// rave/config/toml_table.hpp - the host's one way of reading TOML (pipeline configs, experiment
// files, plugin option defaults).
//
// A TomlTable wraps one toml++ table of a parsed file and gives typed, checked reads. Every
// error is an InputError of the form
//
//   FILE:LINE: [CONTEXT: ]key 'QUALIFIED': expected WHAT, found WHAT-IT-WAS
//
// e.g. `default.toml:6: key 'filter.window': expected an integer, found the string "five"` or
// `exp.toml:4: [[pipeline]] 1: unknown key 'colour'; expected one of config, label, name`.
// A reader remembers the keys it was asked for; finish() then refuses every other key of the
// table, listing the ones asked for, so that the allowed keys are written once (by the reads).
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "rave/plugin.h"

namespace rave {

// Parses TOML text; a syntax error becomes `FILE:LINE: invalid TOML: ...`.
toml::table parse_toml(std::string_view text, const std::string& file);
// Reads and parses a file; `FILE: cannot open ...` when it cannot be read.
toml::table parse_toml_file(const std::filesystem::path& file);

// "the string \"five\"", "the integer 3", "the number 1.5", "true", "an array", ...
std::string describe_toml(const toml::node& node);

// A number as messages print it: shortest natural form, "inf" / "-inf" for the infinities.
std::string format_toml_number(double value);

// The admissible values of a number: lo <= v <= hi (lo < v with lo_open). NaN is never allowed.
struct NumberRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
};

// A boolean, integer, floating-point or string value, as a plugin option carries it.
struct TomlScalar {
  rave_value_type type = RAVE_VALUE_DOUBLE;
  int64_t int_value = 0;  // RAVE_VALUE_INT, and RAVE_VALUE_BOOL as 0 / 1
  double double_value = 0.0;
  std::string string_value;
  int line = 0;
};

// Parses one TOML value written as text (a plugin's declared default, e.g. "0.1", "true",
// "\"msac\""). InputError names `what` when it is not a boolean, number or string.
TomlScalar parse_toml_scalar(std::string_view text, const std::string& what);

class TomlTable {
 public:
  // The root table of `file` (the name used in messages).
  TomlTable(const toml::table& root, std::string file);

  // [key]: a reader of the sub-table (an empty one when absent; an error when `key` is not a
  // table). Its keys are qualified as 'key.sub' in messages.
  TomlTable table(std::string_view key);
  // [[key]]: one reader per element, in order, their messages prefixed "[[key]] N: ". Absent:
  // an empty list, or an error when `required`.
  std::vector<TomlTable> tables(std::string_view key, bool required = false);

  // Typed reads: nullopt when the key is absent; an error naming the key when the value has the
  // wrong type or lies outside its range.
  std::optional<bool> boolean(std::string_view key);
  std::optional<double> number(std::string_view key, const NumberRange& range = {});
  std::optional<int64_t> integer(std::string_view key, int64_t lo, int64_t hi);
  std::optional<uint64_t> unsigned_integer(std::string_view key);
  std::optional<std::string> string(std::string_view key);
  std::optional<std::vector<std::string>> strings(std::string_view key);
  // An array of exactly `count` finite numbers.
  std::optional<std::vector<double>> numbers(std::string_view key, std::size_t count);
  std::optional<TomlScalar> scalar(std::string_view key);
  // The same reads with the key required: absent is an error (expected WHAT, found nothing).
  std::string require_string(std::string_view key);

  // Shorthands that leave `value` (its default) alone when the key is absent.
  void read(std::string_view key, bool& value);
  void read(std::string_view key, double& value, const NumberRange& range = {});
  void read(std::string_view key, int& value, int lo, int hi);
  void read(std::string_view key, uint64_t& value);

  // The raw node of a key with a syntax of its own (nullptr when absent); marks the key read.
  const toml::node* node(std::string_view key);
  // Every key of the table, in the file's order of keys (toml++: sorted by name).
  std::vector<std::string> keys() const;
  // False for a [key] table that is absent from the file.
  bool present() const { return table_ != nullptr; }

  // Refuses every key no read asked for; `noun` is "key" or, for a file's top level, "table".
  void finish(std::string_view noun = "key") const;

  // Throws `FILE:LINE: [CONTEXT: ]key 'QUALIFIED': expected EXPECTED, found FOUND`.
  [[noreturn]] void fail(const toml::node& node, std::string_view key, const std::string& expected,
                         const std::string& found) const;
  // The same at the table's own line, for a key that is missing or a rule across keys.
  [[noreturn]] void fail(std::string_view key, const std::string& expected,
                         const std::string& found) const;
  // "FILE:LINE: [CONTEXT: ]" for a node of this table (the table's own line without one), for
  // messages of the caller's own.
  std::string where(const toml::node* node = nullptr) const;
  // 'filter.window' for key 'window' of [filter].
  std::string qualified(std::string_view key) const;
  const std::string& file() const { return file_; }

 private:
  TomlTable(const toml::table* table, std::string file, std::string key_prefix, std::string context,
            int line);

  const toml::table* table_;
  std::string file_;
  std::string key_prefix_;  // "filter." for [filter], "" at the root and in [[...]] elements
  std::string context_;     // "[[pipeline]] 2: " for an element of an array of tables
  int line_;
  std::set<std::string, std::less<>> asked_;
};

}  // namespace rave
