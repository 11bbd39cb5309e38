#include "rave/experiment/run_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "rave/config.hpp"
#include "rave/loader.hpp"

namespace {

const char* kSequence = "synthetic:automotive_2d:scans=25,seed=3";

const rave::PluginRegistry& registry() {
  static const std::unique_ptr<rave::PluginRegistry> r = [] {
    auto loaded = std::make_unique<rave::PluginRegistry>();
    loaded->load_path(rave::PluginRegistry::search_path(nullptr));
    return loaded;
  }();
  return *r;
}

rave::Config default_config() {
  return rave::load_config(std::string(RAVE_SOURCE_DIR) + "/configs/default.toml");
}

}  // namespace

TEST(RunSequence, StreamedAndInMemoryRunsAgreeScanByScan) {
  rave::Pipeline pipeline(default_config(), registry());
  const auto streamed_source = rave::io::open_source(kSequence);
  std::size_t observed = 0;
  const rave::SequenceRun streamed =
      rave::run_sequence(pipeline, *streamed_source,
                         [&](const rave::Scan&, const rave::ScanEstimate&) { ++observed; });
  EXPECT_EQ(observed, 25u);
  EXPECT_EQ(streamed.scans, 25u);
  ASSERT_EQ(streamed.estimates.size(), 25u);
  ASSERT_EQ(streamed.runtimes_us.size(), 25u);

  const auto source = rave::io::open_source(kSequence);
  const std::vector<rave::Scan> scans = rave::io::read_all(*source);
  // The same pipeline again: run_sequence resets it, so no warm start leaks in.
  const rave::SequenceRun in_memory = rave::run_sequence(pipeline, scans, source->truth());
  EXPECT_EQ(in_memory.detections, streamed.detections);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    EXPECT_EQ(in_memory.estimates[k].status, streamed.estimates[k].status) << k;
    EXPECT_EQ(in_memory.estimates[k].velocity, streamed.estimates[k].velocity) << k;
    EXPECT_FALSE(in_memory.estimates[k].vz_observable);  // a 2-D scenario
  }
  EXPECT_EQ(in_memory.score.errors.rmse.x(), streamed.score.errors.rmse.x());
}

TEST(RunSequence, ScoresAgainstTheTruthAndTheLabels) {
  rave::Pipeline pipeline(default_config(), registry());
  const auto source = rave::io::open_source(kSequence);
  const rave::SequenceRun run = rave::run_sequence(pipeline, *source);
  ASSERT_TRUE(run.has_truth);
  EXPECT_EQ(run.score.truth_rows, 25u);
  EXPECT_EQ(run.score.ok + run.score.zero_velocity + run.score.rejected + run.score.failed, 25u);
  EXPECT_GT(run.score.coverage, 0.9);
  // Synthetic data at 0.05 m/s noise: RANSAC + LS lands within a few cm/s.
  EXPECT_LT(run.score.errors.rmse.x(), 0.1);
  EXPECT_TRUE(std::isnan(run.score.errors.rmse.z()));
  ASSERT_TRUE(run.inliers.labelled);
  EXPECT_GT(run.inliers.precision(), 0.9);
  EXPECT_GT(run.inliers.recall(), 0.5);
}

TEST(RunSequence, WithoutTruthOnlyCountsStatuses) {
  rave::Pipeline pipeline(default_config(), registry());
  const auto source = rave::io::open_source(kSequence);
  const std::vector<rave::Scan> scans = rave::io::read_all(*source);
  const rave::SequenceRun run = rave::run_sequence(pipeline, scans, nullptr);
  EXPECT_FALSE(run.has_truth);
  EXPECT_EQ(run.score.scored, 0u);
  EXPECT_EQ(run.score.ok + run.score.zero_velocity + run.score.rejected + run.score.failed, 25u);
}

TEST(RunSequence, QuantilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(rave::quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(rave::quantile({1, 2, 3, 4, 5}, 0.95), 4.8);
  EXPECT_TRUE(std::isnan(rave::quantile({}, 0.5)));
  const rave::TimingSummary t = rave::summarize_times({1, 2, 3, 10});
  EXPECT_DOUBLE_EQ(t.median_us, 2.5);
  EXPECT_DOUBLE_EQ(t.mean_us, 4.0);
}
