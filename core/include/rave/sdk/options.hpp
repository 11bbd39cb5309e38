// rave/sdk/options.hpp - a plugin's options, declared once.
//
// A plugin keeps its options in an aggregate with default member initializers (PoseLib's
// options structs are the model) and declares each key once, in an OptionTable:
//
//   struct MyOptions {
//     double inlier_threshold = 0.15;  // [m/s]
//     Kind kind = Kind::count;
//   };
//   inline const rave::sdk::OptionTable<MyOptions> kMyOptions{
//       {rave::sdk::option("inlier_threshold", &MyOptions::inlier_threshold,
//                          rave::sdk::Range::greater_than(0), "Inlier bound [m/s], > 0."),
//        rave::sdk::choice("kind", &MyOptions::kind, {{"count", Kind::count}, {"msac",
//        Kind::msac}},
//                          "Score: \"count\" or \"msac\".")}};
//
// From that one declaration come both sides of the contract:
//  - kMyOptions.read(config) fills a MyOptions from the host's rave_config: each key is checked
//    for its type and range (errors name the key, what was expected, what was found, and the
//    entry's index), an absent key keeps the struct's default;
//  - kMyOptions.info() is the descriptor's rave_option_info table: key, type, the struct's
//    default written as TOML text, and the help sentence.
// So the default member initializer is the only place a default is written. Nested fields are
// reached by a path of member pointers (rave::sdk::path(&A::b, &B::c)); a group of options that
// several plugins share (the losses, losses.hpp) is a function returning options over a member.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "rave/plugin.h"

namespace rave::sdk {

// An error with the rave_status to report. Throw it from a constructor or a call.
class Error : public std::runtime_error {
 public:
  Error(rave_status status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  rave_status status() const { return status_; }

 private:
  rave_status status_;
};

// A configuration error blamed on one entry (index into rave_config.entries, or -1).
class ConfigError : public Error {
 public:
  ConfigError(int32_t entry_index, const std::string& message)
      : Error(RAVE_STATUS_INVALID_CONFIG, message), entry_index_(entry_index) {}
  int32_t entry_index() const { return entry_index_; }

 private:
  int32_t entry_index_;
};

// Allowed range of a numeric option. Unset bounds are unbounded.
struct Range {
  std::optional<double> min;
  std::optional<double> max;
  bool min_open = false;  // true: value must be > min instead of >=
  bool max_open = false;

  static Range at_least(double lo) { return {lo, std::nullopt, false, false}; }
  static Range greater_than(double lo) { return {lo, std::nullopt, true, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  // (lo, hi]: e.g. a probability that must be positive.
  static Range above_up_to(double lo, double hi) { return {lo, hi, true, false}; }
};

// Typed, checked access to a plugin's configuration. Every get_* names the key in its errors;
// finish() (called by the SDK after the constructor) refuses the keys nobody read.
class ConfigReader {
 public:
  explicit ConfigReader(const rave_config* config) {
    if (config != nullptr && config->entry_count > 0) {
      entries_ = std::span(config->entries, config->entry_count);
    }
    used_.assign(entries_.size(), false);
  }

  double get_double(std::string_view key, double fallback, Range range = {}) {
    const int32_t i = find(key);
    if (i < 0) return fallback;
    const rave_config_entry& e = entries_[static_cast<std::size_t>(i)];
    double value = 0;
    if (e.type == RAVE_VALUE_DOUBLE) {
      value = e.double_value;
    } else if (e.type == RAVE_VALUE_INT) {
      value = static_cast<double>(e.int_value);
    } else {
      throw ConfigError(
          i, "key '" + std::string(key) + "': expected a number, found " + type_name(e.type));
    }
    check_range(i, key, value, range);
    return value;
  }

  int64_t get_int(std::string_view key, int64_t fallback, Range range = {}) {
    const int32_t i = find(key);
    if (i < 0) return fallback;
    const rave_config_entry& e = entries_[static_cast<std::size_t>(i)];
    if (e.type != RAVE_VALUE_INT) {
      throw ConfigError(
          i, "key '" + std::string(key) + "': expected an integer, found " + type_name(e.type));
    }
    check_range(i, key, static_cast<double>(e.int_value), range);
    return e.int_value;
  }

  bool get_bool(std::string_view key, bool fallback) {
    const int32_t i = find(key);
    if (i < 0) return fallback;
    const rave_config_entry& e = entries_[static_cast<std::size_t>(i)];
    if (e.type != RAVE_VALUE_BOOL) {
      throw ConfigError(
          i, "key '" + std::string(key) + "': expected true or false, found " + type_name(e.type));
    }
    return e.int_value != 0;
  }

  // A string option restricted to `allowed` (empty = any string).
  std::string get_string(std::string_view key, std::string fallback,
                         std::span<const std::string_view> allowed = {}) {
    const int32_t i = find(key);
    if (i < 0) return fallback;
    const rave_config_entry& e = entries_[static_cast<std::size_t>(i)];
    if (e.type != RAVE_VALUE_STRING || e.string_value == nullptr) {
      throw ConfigError(
          i, "key '" + std::string(key) + "': expected a string, found " + type_name(e.type));
    }
    std::string value = e.string_value;
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw ConfigError(i, "key '" + std::string(key) + "': expected one of " + list +
                               ", found \"" + value + "\"");
    }
    return value;
  }

  // Throws for the first entry that no get_* asked for.
  void finish() const {
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (!used_[i]) {
        const char* key = entries_[i].key != nullptr ? entries_[i].key : "(null)";
        throw ConfigError(static_cast<int32_t>(i), "unknown key '" + std::string(key) + "'");
      }
    }
  }

 private:
  int32_t find(std::string_view key) {
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (entries_[i].key != nullptr && key == entries_[i].key) {
        used_[i] = true;
        return static_cast<int32_t>(i);
      }
    }
    return -1;
  }

  static std::string type_name(rave_value_type t) {
    switch (t) {
      case RAVE_VALUE_BOOL:
        return "a boolean";
      case RAVE_VALUE_INT:
        return "an integer";
      case RAVE_VALUE_DOUBLE:
        return "a floating-point number";
      case RAVE_VALUE_STRING:
        return "a string";
      default:
        return "a value of unknown type " + std::to_string(t);
    }
  }

  static void check_range(int32_t i, std::string_view key, double value, const Range& r) {
    const bool below = r.min && (r.min_open ? !(value > *r.min) : !(value >= *r.min));
    const bool above = r.max && (r.max_open ? !(value < *r.max) : !(value <= *r.max));
    if (!below && !above && !std::isnan(value)) return;
    std::string allowed;
    if (r.min) allowed += (r.min_open ? "> " : ">= ") + format(*r.min);
    if (r.min && r.max) allowed += " and ";
    if (r.max) allowed += (r.max_open ? "< " : "<= ") + format(*r.max);
    throw ConfigError(i, "key '" + std::string(key) + "': expected a value " + allowed +
                             ", found " + format(value));
  }

  static std::string format(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
  }

  std::span<const rave_config_entry> entries_;
  std::vector<bool> used_;
};

// ---------------------------------------------------------------------------------------------
// Declaring options
// ---------------------------------------------------------------------------------------------

// The field an option fills: a chain of member pointers from the options struct Root.
template <class Root, class Field>
struct FieldPath {
  std::function<Field&(Root&)> get;
  const Field& operator()(const Root& root) const { return get(const_cast<Root&>(root)); }
  Field& operator()(Root& root) const { return get(root); }
};

namespace detail {

template <class C, class T>
T& follow(C& object, T C::*member) {
  return object.*member;
}
template <class C, class T, class... Rest>
auto& follow(C& object, T C::*member, Rest... rest) {
  return follow(object.*member, rest...);
}

}  // namespace detail

// path(&Options::sampling, &SamplingOptions::stopping, &StoppingOptions::max_iterations).
template <class C, class T, class... Rest>
auto path(T C::*first, Rest... rest) {
  using Field =
      std::remove_reference_t<decltype(detail::follow(std::declval<C&>(), first, rest...))>;
  return FieldPath<C, Field>{
      [=](C& root) -> Field& { return detail::follow(root, first, rest...); }};
}

// The same path seen from a struct that holds Root at `member` (for shared option groups).
template <class Outer, class Root, class Field>
FieldPath<Outer, Field> under(Root Outer::*member, FieldPath<Root, Field> inner) {
  return {[=](Outer& outer) -> Field& { return inner(outer.*member); }};
}

// One declared option of the options struct Options.
template <class Options>
struct Option {
  const char* key;
  rave_value_type type;
  const char* help;
  // Reads the key into its field, keeping the field's value when the key is absent.
  std::function<void(ConfigReader&, Options&)> read;
  // The field's value in `defaults`, as TOML text.
  std::function<std::string(const Options&)> toml_default;
};

// TOML text of a double that reads back to the same bits (shortest round trip); always a TOML
// float (1 -> "1.0"), so that the table shows a floating-point option as one.
inline std::string toml_double(double value) {
  char buffer[64];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  std::string text(buffer, end);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // "n": inf, nan
  return text;
}

// A number, integer or boolean option; the type follows the field (double, an integer type or
// bool). `range` bounds a number or an integer and is checked by the reader.
template <class Options, class Field>
Option<Options> option(const char* key, FieldPath<Options, Field> field, Range range,
                       const char* help) {
  if constexpr (std::is_same_v<Field, bool>) {
    return {key, RAVE_VALUE_BOOL, help,
            [=](ConfigReader& c, Options& o) { field(o) = c.get_bool(key, field(o)); },
            [=](const Options& o) { return std::string(field(o) ? "true" : "false"); }};
  } else if constexpr (std::is_floating_point_v<Field>) {
    return {key, RAVE_VALUE_DOUBLE, help,
            [=](ConfigReader& c, Options& o) { field(o) = c.get_double(key, field(o), range); },
            [=](const Options& o) { return toml_double(field(o)); }};
  } else {
    static_assert(std::is_integral_v<Field>,
                  "an option is a double, an integer, a bool or a choice");
    return {key, RAVE_VALUE_INT, help,
            [=](ConfigReader& c, Options& o) {
              field(o) = static_cast<Field>(c.get_int(key, static_cast<int64_t>(field(o)), range));
            },
            [=](const Options& o) { return std::to_string(field(o)); }};
  }
}

template <class Options, class Field>
Option<Options> option(const char* key, Field Options::*member, Range range, const char* help) {
  return option(key, path(member), range, help);
}

template <class Options, class Field>
Option<Options> option(const char* key, Field Options::*member, const char* help) {
  return option(key, path(member), Range{}, help);
}

template <class Options, class Field>
Option<Options> option(const char* key, FieldPath<Options, Field> field, const char* help) {
  return option(key, std::move(field), Range{}, help);
}

// A string option naming one of `choices`; the field holds the chosen value (an enum, say).
template <class Field>
using Choices = std::vector<std::pair<std::string_view, Field>>;

template <class Options, class Field>
Option<Options> choice(const char* key, FieldPath<Options, Field> field, Choices<Field> choices,
                       const char* help) {
  std::vector<std::string_view> names;
  for (const auto& entry : choices) names.push_back(entry.first);
  auto name_of = [choices](const Field& value) {
    for (const auto& [name, v] : choices) {
      if (v == value) return std::string(name);
    }
    throw std::logic_error("an option's default is not one of its choices");
  };
  return {key, RAVE_VALUE_STRING, help,
          [=](ConfigReader& c, Options& o) {
            const std::string chosen = c.get_string(key, name_of(field(o)), names);
            for (const auto& [name, v] : choices) {
              if (name == chosen) field(o) = v;
            }
          },
          // Appended, not "\"" + name + "\"": GCC 12 at -O3 warns falsely
          // (-Wstringop-overflow) on that operator+ where this is inlined into a large unit.
          [=](const Options& o) {
            std::string quoted = "\"";
            quoted += name_of(field(o));
            quoted += '"';
            return quoted;
          }};
}

template <class Options, class Field>
Option<Options> choice(const char* key, Field Options::*member, Choices<Field> choices,
                       const char* help) {
  return choice(key, path(member), std::move(choices), help);
}

// Options declared apart (a group shared by several plugins) followed by more.
template <class Options>
std::vector<Option<Options>> join(std::vector<Option<Options>> first,
                                  const std::vector<Option<Options>>& second) {
  first.insert(first.end(), second.begin(), second.end());
  return first;
}

// Every option of a plugin, in the order the descriptor lists them and the reader reads them,
// and the check of the rules between fields (std::invalid_argument naming the key, reported as
// a ConfigError of no single entry).
template <class Options>
class OptionTable {
 public:
  using Validate = void (*)(const Options&);

  explicit OptionTable(std::vector<Option<Options>> options, Validate validate = nullptr)
      : options_(std::move(options)), validate_(validate) {
    const Options defaults{};
    defaults_.reserve(options_.size());  // info_ keeps pointers into these strings
    for (const Option<Options>& o : options_) defaults_.push_back(o.toml_default(defaults));
    for (std::size_t i = 0; i < options_.size(); ++i) {
      info_.push_back({sizeof(rave_option_info), options_[i].type, options_[i].key,
                       defaults_[i].c_str(), options_[i].help});
    }
  }
  OptionTable(const OptionTable&) = delete;  // info_ points into defaults_
  OptionTable& operator=(const OptionTable&) = delete;

  // The options of `config` over the struct's defaults; throws ConfigError.
  Options read(ConfigReader& config) const {
    Options o;
    for (const Option<Options>& option : options_) option.read(config, o);
    if (validate_ != nullptr) {
      try {
        validate_(o);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(-1, e.what());
      }
    }
    return o;
  }

  // The descriptor's table (storage owned by this object).
  std::span<const rave_option_info> info() const { return info_; }
  std::span<const Option<Options>> options() const { return options_; }

 private:
  std::vector<Option<Options>> options_;
  std::vector<std::string> defaults_;
  std::vector<rave_option_info> info_;
  Validate validate_;
};

}  // namespace rave::sdk
