// rave plugin-check: the conformance suite (rave/conformance/suite.hpp) over every plugin of one
// library, one PASS or FAIL line per check as it finishes; exit 1 when any failed.
#include <cmath>
#include <cstdio>
#include <string>

#include "args.hpp"
#include "rave/conformance/suite.hpp"

namespace rave::cli {

namespace {

constexpr const char* kPluginCheckUsage =
    "usage: rave plugin-check LIBRARY.so [--tolerance M/S] [--timeout SECONDS]\n"
    "\n"
    "Runs the plugin ABI conformance suite over every plugin of one library and prints a\n"
    "PASS or FAIL line per check; exits 1 when any check fails. Each check runs in a child\n"
    "process, so a crash or a hang fails the check instead of the checker.\n"
    "\n"
    "library:  load, entry-symbol, abi-version (same major as this rave), library-table\n"
    "plugin:   descriptor      id, kind, version, description, options well formed\n"
    "          create-destroy  many instances made and freed, instance table complete\n"
    "          unknown-key     a config with an unknown key refused with a message\n"
    "          option-defaults each listed option, at its default, accepted\n"
    "          bad-arguments   dimensions 4 and a short mask refused with a status\n"
    "          empty-scan, nan-detections, too-few-detections, degenerate-geometry\n"
    "                          answered with a status (and a message), never a crash\n"
    "          finite-output   a clean scan's answer passes the host's output check (finite\n"
    "                          velocity, 0/1 mask matching the inlier count, symmetric positive\n"
    "                          semi-definite covariance; see docs/abi.md)\n"
    "          determinism     same input and seed give the same bits, on any instance\n"
    "          thread-safety   two instances on two threads give the one-thread results\n"
    "          accuracy        synthetic 2-D and 3-D scans, 200 detections, 20% outliers\n"
    "                          (rejectors; solvers get the true inlier mask): velocity error\n"
    "                          below --tolerance\n"
    "\n"
    "  --tolerance M/S   largest accepted velocity error [m/s] (default 0.1)\n"
    "  --timeout S       seconds a check may take before it fails as hung (default 120)\n"
    "\n"
    "The same checks run from a plugin's own gtest: see rave/conformance/gtest.hpp.\n";

conformance::Options parse_plugin_check_options(const Args& args) {
  conformance::Options options;
  options.tolerance = args.number<double>("--tolerance", "0.1", "a velocity error > 0 [m/s]",
                                          [](double t) { return std::isfinite(t) && t > 0.0; });
  options.timeout_s = args.number<unsigned>("--timeout", "120", "whole seconds > 0",
                                            [](unsigned s) { return s > 0; });
  return options;
}

void print(const conformance::CheckResult& r) {
  std::printf("%s %s%s%s\n", r.pass ? "PASS" : "FAIL", r.name.c_str(), r.detail.empty() ? "" : ": ",
              r.detail.c_str());
  std::fflush(stdout);
}

}  // namespace

int run_plugin_check(int argc, char** argv) {
  const Args args(argc, argv, 2, {"--tolerance", "--timeout"}, {});
  if (args.print_help(kPluginCheckUsage)) return 0;
  if (args.positional().size() != 1) throw UsageError("expected one plugin library");
  const conformance::Options options = parse_plugin_check_options(args);
  const std::string library = args.positional()[0];
  const auto results = conformance::check_library(library, options, print);
  const int failed = conformance::failures(results);
  std::printf("plugin-check %s: %zu checks, %d failed\n", library.c_str(), results.size(), failed);
  return failed == 0 ? 0 : 1;
}

}  // namespace rave::cli
