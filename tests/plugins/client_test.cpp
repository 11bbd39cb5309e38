// The host's typed client (rave/plugins/client.hpp): config entries that stay valid, create
// results, the calls with their statuses, the guard byte behind the mask, and host bugs refused.
#include "rave/plugins/client.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "rave/loader.hpp"
#include "rave/synthetic.hpp"

namespace {

using ::testing::HasSubstr;

const rave::PluginRegistry& registry() {
  static rave::PluginRegistry r;
  static const bool loaded = [] {
    r.load_path({RAVE_BUILD_PLUGIN_DIR});
    return true;
  }();
  (void)loaded;
  return r;
}

const rave_plugin_descriptor& plugin(const char* id, rave_plugin_kind kind) {
  return *registry().find(id, kind).descriptor;
}

rave::synthetic::LabeledScan scan(int dims = 3) {
  rave::synthetic::ScanSpec spec;
  spec.dimensions = dims;
  spec.outlier_fraction = 0.2;
  spec.seed = 3;
  return rave::synthetic::make_scan(spec);
}

// A rejector that writes one flag more than its capacity, against the raw ABI on purpose.
const char* empty_error(const rave_plugin_instance*) { return ""; }
void destroy_overflowing(rave_plugin_instance* instance) { delete instance; }
rave_status overflowing_reject(rave_plugin_instance*, const rave_rejector_input* in,
                               rave_rejector_output* out, rave_rejector_stats* stats) {
  for (uint32_t i = 0; i <= in->detections.count; ++i) out->inlier_mask[i] = 1;
  stats->inliers = in->detections.count;
  return RAVE_STATUS_OK;
}
rave_status overflowing_create(const rave_config*, rave_plugin_instance** out, rave_create_error*) {
  *out = new rave_plugin_instance{
      sizeof(rave_plugin_instance), nullptr, empty_error, destroy_overflowing,
      overflowing_reject,           nullptr};
  return RAVE_STATUS_OK;
}
const rave_plugin_descriptor kOverflowing = {sizeof(rave_plugin_descriptor),
                                             RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
                                             "overflowing",
                                             "0",
                                             "writes past its mask",
                                             0,
                                             nullptr,
                                             overflowing_create,
                                             0};  // capabilities: a plain 1.0-style rejector

TEST(PluginConfig, EntriesPointIntoTheirOwnStringsAfterGrowthCopiesAndMoves) {
  rave::PluginConfig config;
  config.set("score", "msac").set("inlier_threshold", 0.2).set("max_iterations", 50);
  for (int i = 0; i < 20; ++i) {
    config.set("key_that_is_long_enough_to_allocate_" + std::to_string(i), i);
  }
  const rave::PluginConfig copy = config;
  rave::PluginConfig source(copy);
  const rave::PluginConfig moved(std::move(source));
  for (const rave::PluginConfig* c :
       std::initializer_list<const rave::PluginConfig*>{&config, &copy, &moved}) {
    const rave_config& v = c->view();
    ASSERT_EQ(v.entry_count, 23u);
    EXPECT_STREQ(v.entries[0].key, "score");
    EXPECT_EQ(v.entries[0].type, RAVE_VALUE_STRING);
    EXPECT_STREQ(v.entries[0].string_value, "msac");
    EXPECT_EQ(v.entries[1].double_value, 0.2);
    EXPECT_EQ(v.entries[2].type, RAVE_VALUE_INT);
    EXPECT_EQ(v.entries[2].int_value, 50);
    EXPECT_EQ(v.entries[2].string_value, nullptr);
    EXPECT_STREQ(v.entries[22].key, "key_that_is_long_enough_to_allocate_19");
  }
  EXPECT_EQ(rave::PluginConfig().view().entries, nullptr);
}

TEST(PluginClient, ARefusedCreateGivesStatusMessageAndTheEntryToBlame) {
  rave::PluginConfig config;
  config.set("inlier_threshold", 0.2).set("inlier_treshold", 0.2);
  const rave::CreateResult created =
      rave::try_create(plugin("ransac", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR), &config.view());
  EXPECT_FALSE(created.ok());
  EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG);
  EXPECT_EQ(created.entry_index, 1);
  EXPECT_THAT(created.message, HasSubstr("inlier_treshold"));
  EXPECT_FALSE(created.refused_but_set_out);
  try {
    rave::PluginInstance instance(plugin("ransac", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR), config);
    ADD_FAILURE() << "created";
  } catch (const rave::PluginError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("plugin 'ransac' could not be created (invalid configuration)"));
  }
}

TEST(PluginClient, RejectsAndSolvesAScanWithEveryOutputFilled) {
  const auto data = scan();
  rave::PluginInstance ransac(plugin("ransac", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR));
  rave::RejectRequest reject;
  reject.scan = &data.scan;
  reject.seed = 11;
  const rave::RejectResult rejection = ransac.reject(reject);
  ASSERT_TRUE(rejection.ok()) << rejection.error;
  EXPECT_EQ(rejection.mask.size(), data.scan.size());
  EXPECT_FALSE(rejection.wrote_past_mask);
  EXPECT_EQ(rejection.stats.struct_size, sizeof(rave_rejector_stats));
  EXPECT_GT(rejection.stats.inliers, 200u);
  // 0.05 m/s Doppler noise on 240 inliers: a few mm/s per axis; 0.05 is a wide bound.
  EXPECT_LT((rejection.velocity - data.velocity).norm(), 0.05);

  rave::PluginInstance ls(plugin("ls", RAVE_PLUGIN_KIND_SOLVER));
  rave::SolveRequest solve;
  solve.scan = &data.scan;
  solve.inlier_mask = rejection.mask;
  solve.initial_velocity = rejection.velocity;
  const rave::SolveResult solution = ls.solve(solve);
  ASSERT_TRUE(solution.ok()) << solution.error;
  EXPECT_LT((solution.velocity - data.velocity).norm(), 0.05);
  EXPECT_TRUE(solution.covariance.allFinite());
  EXPECT_EQ(solution.stats.termination, RAVE_TERMINATION_CLOSED_FORM);
}

TEST(PluginClient, AFailedCallCarriesTheStatusAndTheInstancesMessage) {
  const auto data = scan();
  rave::PluginInstance ls(plugin("ls", RAVE_PLUGIN_KIND_SOLVER));
  std::vector<uint8_t> two(data.scan.size(), 0);
  two[0] = two[1] = 1;
  rave::SolveRequest solve;
  solve.scan = &data.scan;
  solve.inlier_mask = two;
  rave::SolveResult result = ls.solve(solve);
  EXPECT_EQ(result.status, RAVE_STATUS_TOO_FEW_DETECTIONS);
  EXPECT_FALSE(result.error.empty());
  EXPECT_EQ(result.error, ls.last_error());
  // The same result object reused for a good call clears the message.
  solve.inlier_mask = data.is_inlier;
  ls.solve(solve, result);
  EXPECT_TRUE(result.ok());
  EXPECT_EQ(result.error, "");
}

TEST(PluginClient, TheGuardByteShowsAWritePastTheMaskCapacity) {
  const auto data = scan();
  rave::PluginInstance overflowing(kOverflowing);
  rave::RejectRequest request;
  request.scan = &data.scan;
  const rave::RejectResult result = overflowing.reject(request);
  EXPECT_TRUE(result.wrote_past_mask);
  EXPECT_EQ(result.mask.size(), data.scan.size());
}

TEST(PluginClient, HostBugsThrowInsteadOfReachingThePlugin) {
  const auto data = scan();
  rave::PluginInstance ls(plugin("ls", RAVE_PLUGIN_KIND_SOLVER));
  rave::SolveRequest solve;
  EXPECT_THROW(ls.solve(solve), std::invalid_argument);  // no scan
  solve.scan = &data.scan;
  const std::vector<uint8_t> short_mask(3, 1);
  solve.inlier_mask = short_mask;
  EXPECT_THROW(ls.solve(solve), std::invalid_argument);
  rave::RejectRequest reject;
  reject.scan = &data.scan;
  EXPECT_THROW(ls.reject(reject), std::invalid_argument);  // a solver has no reject
}

TEST(PluginClient, InstancesMoveWithoutBeingDestroyedTwice) {
  std::vector<rave::PluginInstance> instances;
  for (int i = 0; i < 8; ++i) instances.emplace_back(plugin("ls", RAVE_PLUGIN_KIND_SOLVER));
  const auto data = scan(2);
  rave::SolveRequest solve;
  solve.scan = &data.scan;
  solve.dimensions = 2;
  solve.inlier_mask = data.is_inlier;
  for (rave::PluginInstance& instance : instances) EXPECT_TRUE(instance.solve(solve).ok());
}

}  // namespace
