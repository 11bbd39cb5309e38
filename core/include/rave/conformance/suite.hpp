// rave/conformance/suite.hpp - the conformance suite of the plugin ABI (rave/plugin.h) as a
// library: `rave plugin-check` is a thin command over it, and a plugin author runs the same
// checks from their own gtest through rave/conformance/gtest.hpp (Ceres' GradientChecker and
// PJRT's RegisterTestCApiFactory are the models).
//
// Library checks (a failure stops the run: the plugins cannot be trusted):
//   load, entry-symbol, abi-version (same major as this rave), library-table
// Plugin checks, in this order (a failed descriptor or create-destroy skips the rest):
//   descriptor      id, kind, version, description, options well formed
//   create-destroy  many instances made and freed, instance table complete
//   unknown-key     a config with an unknown key refused with a message naming it
//   option-defaults each listed option, at its default, accepted
//   bad-arguments   dimensions 4 and a short mask refused with a status
//   empty-scan, nan-detections, too-few-detections, degenerate-geometry
//                   answered with a status (and a message), never a crash
//   finite-output   a clean scan's answer passes validate_*_output (rave/plugins/validate.hpp),
//                   the rule the pipeline applies
//   determinism     same input and seed give the same bits, on any instance
//   thread-safety   two instances on two threads give the one-thread results
//   accuracy        synthetic 2-D and 3-D scans, 200 detections, 20% outliers (solvers get the
//                   true inlier mask): velocity error below Options::tolerance
// ABI 1.1, each by what the descriptor's `capabilities` announce:
//   linear-model    LINEAR_MODEL: a single radar's model (n = dims, a_i = p_i/|p_i|) answered as
//                   the plain call (same mask, solution within 1e-9); planar (vx, vy, wz) and
//                   full (v, w) rig problems with 20% outliers within Options::tolerance per
//                   unknown. Not announced (a 1.0 plugin): the client refuses it a model.
//   hypotheses      a rejector asked for 4 modes on a scene of two motions: 1 to 4 modes, mode 0
//                   the 1.0 fields, masks of 0/1 holding each mode's inlier count (the rule of
//                   validate_rejector_output); with HYPOTHESES at least two modes.
//   row-scale       per-row scales are accepted; with ROW_SCALE a 50 m/s outlier given a scale
//                   1e6 times the others' does not move the answer beyond Options::tolerance.
// Each check runs in a forked child process (Options::isolate), so that a plugin that crashes,
// aborts or hangs fails that check, with the signal named, instead of taking the caller down.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "rave/plugin.h"

namespace rave::conformance {

struct Options {
  double tolerance = 0.1;    // largest accepted velocity error of the accuracy check [m/s]
  unsigned timeout_s = 120;  // seconds a check may take before it fails as hung (isolated only)
  bool isolate = true;       // run each check in a forked child
};

struct CheckResult {
  std::string name;  // "load", ... or "<plugin id>: <check>"
  bool pass = true;
  std::string detail;  // what was measured, or what is wrong
};

// Called after each check, as it finishes (the command line prints it).
using ResultCallback = std::function<void(const CheckResult&)>;

// The names of the plugin checks, in the order they run.
const std::vector<std::string>& plugin_check_names();

// One plugin check by name (std::invalid_argument for an unknown name). The result's name is
// "<id>: <check>".
CheckResult run_plugin_check(const rave_plugin_descriptor& plugin, const std::string& check,
                             const Options& options);

// Every plugin check of one plugin, e.g. a plugin linked into the caller's test.
std::vector<CheckResult> check_plugin(const rave_plugin_descriptor& plugin, const Options& options,
                                      const ResultCallback& on_result = {});

// The library checks. When they pass, the library stays loaded for the rest of the process (a
// plugin's static destructors run after the caller's) and `plugins` lists its descriptors.
struct CheckedLibrary {
  std::vector<CheckResult> results;
  std::vector<const rave_plugin_descriptor*> plugins;
  bool passed() const;
};
CheckedLibrary check_library_table(const std::filesystem::path& library, const Options& options,
                                   const ResultCallback& on_result = {});

// The library checks, then every plugin's checks.
std::vector<CheckResult> check_library(const std::filesystem::path& library, const Options& options,
                                       const ResultCallback& on_result = {});

// The number of failed results.
int failures(const std::vector<CheckResult>& results);

}  // namespace rave::conformance
