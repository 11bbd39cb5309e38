// The conformance suite as a library: it fails exactly the checks a broken plugin breaks, with a
// message naming what is wrong, and passes real plugins. Broken plugins are the libraries of
// tests/plugin_check/broken and plugins written here against the raw C ABI (their point is to
// break it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include "rave/conformance/suite.hpp"

namespace {

using rave::conformance::CheckResult;
using ::testing::HasSubstr;

std::filesystem::path broken(const std::string& name) {
  return std::filesystem::path(RAVE_BROKEN_PLUGIN_DIR) / ("librave_broken_" + name + ".so");
}

std::filesystem::path built(const std::string& name) {
  return std::filesystem::path(RAVE_BUILD_PLUGIN_DIR) / ("librave_" + name + ".so");
}

std::set<std::string> failed_names(const std::vector<CheckResult>& results) {
  std::set<std::string> names;
  for (const CheckResult& r : results) {
    if (!r.pass) names.insert(r.name);
  }
  return names;
}

const CheckResult* find(const std::vector<CheckResult>& results, const std::string& name) {
  for (const CheckResult& r : results) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Plugins broken on purpose, written against the raw ABI
// ---------------------------------------------------------------------------------------------

// A rejector that flags every detection an inlier but reports one inlier fewer, and otherwise
// follows the contract (refuses unknown keys, bad dimensions and short masks, gives a message).
struct MiscountingRejector {
  rave_plugin_instance table{};
};

const char* no_error(const rave_plugin_instance*) { return "bad input"; }
void destroy_miscounting(rave_plugin_instance* instance) {
  delete static_cast<MiscountingRejector*>(instance->self);
}

rave_status miscounting_reject(rave_plugin_instance*, const rave_rejector_input* in,
                               rave_rejector_output* out, rave_rejector_stats* stats) {
  const uint32_t n = in->detections.count;
  if (in->dimensions != 2 && in->dimensions != 3) return RAVE_STATUS_INVALID_ARGUMENT;
  if (out->mask_capacity < n) return RAVE_STATUS_INVALID_ARGUMENT;
  if (n < in->dimensions) return RAVE_STATUS_TOO_FEW_DETECTIONS;
  for (uint32_t i = 0; i < n; ++i) out->inlier_mask[i] = 1;
  for (double& v : out->velocity) v = 0.0;
  stats->inliers = n - 1;
  return RAVE_STATUS_OK;
}

rave_status miscounting_create(const rave_config* config, rave_plugin_instance** out,
                               rave_create_error* error) {
  if (config != nullptr && config->entry_count > 0) {
    std::snprintf(error->message, error->message_capacity, "unknown key '%s'",
                  config->entries[0].key);
    error->entry_index = 0;
    return RAVE_STATUS_INVALID_CONFIG;
  }
  auto* self = new MiscountingRejector;
  self->table = {sizeof(rave_plugin_instance), self,   no_error, destroy_miscounting,
                 miscounting_reject,           nullptr};
  *out = &self->table;
  return RAVE_STATUS_OK;
}

const rave_plugin_descriptor kMiscounting = {sizeof(rave_plugin_descriptor),
                                             RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
                                             "miscounting",
                                             "0.0.1",
                                             "flags every detection, reports one fewer",
                                             0,
                                             nullptr,
                                             miscounting_create};

rave_status aborting_create(const rave_config*, rave_plugin_instance**, rave_create_error*) {
  std::abort();
}

const rave_plugin_descriptor kAborting = {sizeof(rave_plugin_descriptor),
                                          RAVE_PLUGIN_KIND_SOLVER,
                                          "aborting",
                                          "0.0.1",
                                          "aborts in create",
                                          0,
                                          nullptr,
                                          aborting_create};

}  // namespace

TEST(Conformance, RealPluginsPassEveryCheck) {
  for (const char* name : {"ls", "ransac"}) {
    const auto results = rave::conformance::check_library(built(name), {});
    EXPECT_EQ(results.size(), 4 + rave::conformance::plugin_check_names().size()) << name;
    EXPECT_EQ(rave::conformance::failures(results), 0) << name;
    for (const CheckResult& r : results) EXPECT_TRUE(r.pass) << r.name << ": " << r.detail;
  }
}

TEST(Conformance, NanSolverFailsEveryCheckThatLooksAtAnOkAnswer) {
  // It answers ok with a NaN velocity and covariance whenever the SDK lets the call through: the
  // checks that validate an ok answer fail. The SDK itself refuses NaN detections and bad
  // arguments before the solver runs, and the config, determinism and thread checks (the same
  // NaN bits every time) pass.
  const auto results = rave::conformance::check_library(broken("returns_nan"), {});
  EXPECT_EQ(failed_names(results),
            (std::set<std::string>{"broken_nan: too-few-detections", "broken_nan: empty-scan",
                                   "broken_nan: degenerate-geometry", "broken_nan: finite-output",
                                   "broken_nan: row-scale", "broken_nan: accuracy"}));
  const CheckResult* output = find(results, "broken_nan: finite-output");
  ASSERT_NE(output, nullptr);
  EXPECT_THAT(output->detail, HasSubstr("NaN or infinite velocity"));
}

TEST(Conformance, SeedIgnoringRejectorFailsTheRepeatabilityChecks) {
  // Seeded from a call counter and without a refit: different bits on every call (determinism,
  // thread-safety) and an exact fit of a noisy sample (accuracy, 0.15 m/s > 0.1 m/s).
  const auto results = rave::conformance::check_library(broken("ignores_seed"), {});
  EXPECT_EQ(failed_names(results), (std::set<std::string>{"broken_ignores_seed: determinism",
                                                          "broken_ignores_seed: thread-safety",
                                                          "broken_ignores_seed: accuracy"}));
  EXPECT_THAT(find(results, "broken_ignores_seed: determinism")->detail,
              HasSubstr("two calls on one instance with seed 1007 differ"));
}

TEST(Conformance, LibraryChecksStopTheRunWhereTheyFail) {
  const auto missing = rave::conformance::check_library(broken("missing_entry"), {});
  ASSERT_EQ(missing.size(), 2u);
  EXPECT_TRUE(missing[0].pass);
  EXPECT_EQ(missing[1].name, "entry-symbol");
  EXPECT_FALSE(missing[1].pass);
  EXPECT_THAT(missing[1].detail, HasSubstr("no entry symbol 'rave_plugin_entry'"));

  const auto wrong = rave::conformance::check_library(broken("wrong_abi"), {});
  ASSERT_EQ(wrong.size(), 3u);
  EXPECT_EQ(wrong[2].name, "abi-version");
  EXPECT_FALSE(wrong[2].pass);
  EXPECT_THAT(wrong[2].detail,
              HasSubstr("built for rave plugin ABI " + std::to_string(RAVE_ABI_VERSION_MAJOR + 1)));

  const auto absent = rave::conformance::check_library("/nonexistent/librave_x.so", {});
  ASSERT_EQ(absent.size(), 1u);
  EXPECT_EQ(absent[0].name, "load");
  EXPECT_FALSE(absent[0].pass);
}

TEST(Conformance, MiscountedInliersFailTheOutputCheckWithBothCounts) {
  const auto results = rave::conformance::check_plugin(kMiscounting, {});
  // Every ok answer has a mask of n ones and stats.inliers = n - 1; the refusals are fine. The
  // 1.1 checks that read an ok answer (row scales; hypothesis 0's count against its mask) fail
  // too.
  EXPECT_EQ(failed_names(results),
            (std::set<std::string>{"miscounting: finite-output", "miscounting: nan-detections",
                                   "miscounting: degenerate-geometry", "miscounting: accuracy",
                                   "miscounting: hypotheses", "miscounting: row-scale"}));
  const CheckResult* output = find(results, "miscounting: finite-output");
  ASSERT_NE(output, nullptr);
  EXPECT_THAT(output->detail, HasSubstr("reported 199 inliers but its mask holds 200"));
}

TEST(Conformance, ACrashFailsItsCheckWithTheSignalAndTheRunGoesOn) {
  const CheckResult r = rave::conformance::run_plugin_check(kAborting, "create-destroy", {});
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.name, "aborting: create-destroy");
  EXPECT_THAT(r.detail, HasSubstr("crashed with signal 6"));
  // The descriptor itself is sound: that check passes in the same process.
  EXPECT_TRUE(rave::conformance::run_plugin_check(kAborting, "descriptor", {}).pass);
}

TEST(Conformance, UnknownCheckNamesAreRefused) {
  EXPECT_THROW(rave::conformance::run_plugin_check(kMiscounting, "no-such-check", {}),
               std::invalid_argument);
}
