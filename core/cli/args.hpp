// The command-line parsing shared by the rave subcommands: `--name value` options and `--flag`s,
// every unknown or incomplete one refused with the subcommand's usage.
#pragma once

#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "rave/io/number_parse.hpp"
#include "rave/seconds_since.hpp"

namespace rave::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // `valued` options take a value, `flags` do not; anything else not starting with "--" is a
  // positional argument.
  Args(int argc, char** argv, int first, std::set<std::string> valued, std::set<std::string> flags)
      : valued_(std::move(valued)), flags_(std::move(flags)) {
    for (int i = first; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        help_ = true;
      } else if (valued_.count(a) != 0) {
        if (i + 1 >= argc) throw UsageError("option " + a + " needs a value");
        values_[a] = argv[++i];
      } else if (flags_.count(a) != 0) {
        set_.insert(a);
      } else if (a.rfind("--", 0) == 0) {
        throw UsageError("unknown option " + a);
      } else {
        positional_.push_back(a);
      }
    }
  }

  bool help() const { return help_; }
  // The start of every subcommand: on --help prints `usage` and returns true (the subcommand
  // then exits 0 without running).
  bool print_help(const char* usage) const {
    if (help_) std::fputs(usage, stdout);
    return help_;
  }
  // For the subcommands that take no positional argument.
  void refuse_positional() const {
    if (!positional_.empty()) throw UsageError("unexpected argument " + positional_[0]);
  }
  bool flag(const std::string& name) const { return set_.count(name) != 0; }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string value(const std::string& name, const std::string& fallback = "") const {
    const auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }
  std::string require(const std::string& name) const {
    if (!has(name)) throw UsageError("missing required option " + name);
    return value(name);
  }
  // A numeric option's value (`fallback` when not given), parsed whole and accepted by
  // `valid`; otherwise "NAME: expected EXPECTED, found 'TEXT'". One wording for every option.
  template <class T, class Valid>
  T number(const std::string& name, const std::string& fallback, const std::string& expected,
           Valid valid) const {
    const std::string text = value(name, fallback);
    const std::optional<T> parsed = io::parse_number<T>(text);
    if (!parsed || !valid(*parsed)) {
      throw UsageError(name + ": expected " + expected + ", found '" + text + "'");
    }
    return *parsed;
  }
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::set<std::string> valued_, flags_, set_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// Subcommands: each returns the process exit code.
int run_estimate(int argc, char** argv);
int run_convert(int argc, char** argv);
int run_plugins(int argc, char** argv);
int run_eval(int argc, char** argv);
int run_experiment(int argc, char** argv);
int run_experiment_merge(int argc, char** argv);  // rave experiment merge
int run_plugin_check(int argc, char** argv);
int run_rig_estimate(int argc, char** argv);  // rave estimate --rig
int run_odometry(int argc, char** argv);
int run_vehicle_eval(const Args& args);  // rave eval --truth-vehicle

}  // namespace rave::cli
