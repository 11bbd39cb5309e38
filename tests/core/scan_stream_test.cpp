// ScanStream: the same bits as Pipeline::process scan by scan (what `rave estimate` does), and
// the stamp policy (duplicates, stamps going backwards, NaN stamps dropped and counted).
#include "rave/pipeline/scan_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/io/scan_source.hpp"

namespace rave {
namespace {

class ScanStreamTest : public ::testing::Test {
 protected:
  void SetUp() override { registry_.load_path({RAVE_BUILD_PLUGIN_DIR}); }

  static Config default_config() {
    return load_config(std::filesystem::path(RAVE_SOURCE_DIR) / "configs/default.toml");
  }

  PluginRegistry registry_;
};

// Equal bits, NaN included (a failed scan's velocity is NaN on both sides).
bool same_bits(const double* a, const double* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}

void expect_identical(const ScanEstimate& expected, const ScanEstimate& actual, std::size_t k) {
  EXPECT_EQ(expected.status, actual.status) << "scan " << k;
  EXPECT_TRUE(same_bits(expected.velocity.data(), actual.velocity.data(), 3)) << "scan " << k;
  EXPECT_TRUE(same_bits(expected.covariance.data(), actual.covariance.data(), 9)) << "scan " << k;
  EXPECT_EQ(expected.stamp, actual.stamp) << "scan " << k;
  EXPECT_EQ(expected.inliers, actual.inliers) << "scan " << k;
  EXPECT_EQ(expected.inlier_mask, actual.inlier_mask) << "scan " << k;
  EXPECT_EQ(expected.failure, actual.failure) << "scan " << k;
}

// rave estimate's loop, as in core/cli/estimate.cpp, against the stream on the same scans.
void expect_stream_matches_pipeline(const Config& config, const PluginRegistry& registry,
                                    const std::vector<Scan>& scans) {
  Pipeline pipeline(config, registry);
  ScanStream stream(config, registry);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const ScanEstimate expected = pipeline.process(scans[k], k);
    const StreamResult& result = stream.push(scans[k]);
    ASSERT_TRUE(result.estimated()) << "scan " << k;
    EXPECT_EQ(result.scan_index, k);
    expect_identical(expected, result.estimate, k);
  }
  EXPECT_EQ(stream.statistics().scans, scans.size());
  EXPECT_EQ(stream.statistics().dropped(), 0u);
}

TEST_F(ScanStreamTest, SameBitsAsPipelineProcessOnTheRecordedExcerpt) {
  const auto source =
      io::open_source(std::string(RAVE_TEST_DATA_DIR) + "/radarscenes_108_radar3_excerpt");
  const std::vector<Scan> scans = io::read_all(*source);
  ASSERT_GT(scans.size(), 20u);
  expect_stream_matches_pipeline(default_config(), registry_, scans);
}

TEST_F(ScanStreamTest, SameBitsAsPipelineProcessOnASyntheticCrowdWithEveryStatus) {
  const auto source = io::open_source("synthetic:crowd_mover_3d:seed=4,scans=80,detections=120");
  std::vector<Scan> scans = io::read_all(*source);
  // A scan too small to estimate (failed) and a sudden standstill (refused by the filter after
  // moving scans: rejected) among them.
  scans[10].x.resize(2), scans[10].y.resize(2), scans[10].z.resize(2), scans[10].doppler.resize(2);
  scans[10].snr.clear(), scans[10].label.clear();
  for (double& d : scans[20].doppler) d = 0.0;
  ScanStream probe(default_config(), registry_);
  for (const Scan& s : scans) probe.push(s);
  EXPECT_GT(probe.statistics().count(EstimateStatus::failed), 0u);
  EXPECT_GT(probe.statistics().count(EstimateStatus::rejected), 0u);
  EXPECT_GT(probe.statistics().count(EstimateStatus::ok), 0u);
  expect_stream_matches_pipeline(default_config(), registry_, scans);
}

Scan scan_at(double stamp, const std::vector<Scan>& pool, std::size_t k) {
  Scan s = pool[k];
  s.stamp = stamp;
  return s;
}

TEST_F(ScanStreamTest, DuplicateEarlierAndNanStampsAreDroppedCountedAndLeaveNoTrace) {
  const std::vector<Scan> pool =
      io::read_all(*io::open_source("synthetic:handheld_indoor_3d:scans=6"));
  ScanStream stream(default_config(), registry_);
  EXPECT_EQ(stream.push(scan_at(1.0, pool, 0)).verdict, StreamVerdict::estimated);
  const StreamResult& duplicate = stream.push(scan_at(1.0, pool, 1));
  EXPECT_EQ(duplicate.verdict, StreamVerdict::duplicate_stamp);
  EXPECT_EQ(duplicate.estimate.status, EstimateStatus::failed);
  EXPECT_NE(duplicate.estimate.failure.find("duplicate_stamp"), std::string::npos);
  EXPECT_TRUE(std::isnan(duplicate.estimate.velocity.x()));
  EXPECT_EQ(stream.push(scan_at(0.5, pool, 2)).verdict, StreamVerdict::out_of_order_stamp);
  EXPECT_EQ(stream.push(scan_at(NAN, pool, 3)).verdict, StreamVerdict::invalid_stamp);
  EXPECT_EQ(stream.push(scan_at(INFINITY, pool, 3)).verdict, StreamVerdict::invalid_stamp);
  EXPECT_EQ(stream.last_stamp(), 1.0);
  const StreamResult& next = stream.push(scan_at(1.1, pool, 4));
  ASSERT_TRUE(next.estimated());
  EXPECT_EQ(next.scan_index, 1u);  // the dropped scans took no index

  const StreamStatistics& stats = stream.statistics();
  EXPECT_EQ(stats.scans, 6u);
  EXPECT_EQ(stats.estimated(), 2u);
  EXPECT_EQ(stats.count(StreamVerdict::duplicate_stamp), 1u);
  EXPECT_EQ(stats.count(StreamVerdict::out_of_order_stamp), 1u);
  EXPECT_EQ(stats.count(StreamVerdict::invalid_stamp), 2u);
  EXPECT_EQ(stats.dropped(), 4u);
  EXPECT_EQ(stats.detections, pool[0].size() + pool[4].size());

  // The dropped scans left no trace: a pipeline given only the two admitted scans agrees.
  Pipeline pipeline(default_config(), registry_);
  pipeline.process(scan_at(1.0, pool, 0), 0);
  expect_identical(pipeline.process(scan_at(1.1, pool, 4), 1), next.estimate, 1);
}

TEST_F(ScanStreamTest, ResetStartsANewSequence) {
  const std::vector<Scan> pool =
      io::read_all(*io::open_source("synthetic:vehicle_urban_3d:scans=4"));
  ScanStream stream(default_config(), registry_);
  for (const Scan& s : pool) stream.push(s);
  stream.reset();
  EXPECT_TRUE(std::isnan(stream.last_stamp()));
  EXPECT_EQ(stream.statistics().scans, 0u);
  // The first scan again: accepted (no earlier stamp), index 0, the same bits as the first time.
  ScanStream fresh(default_config(), registry_);
  const ScanEstimate first = fresh.push(pool[0]).estimate;
  const StreamResult& again = stream.push(pool[0]);
  ASSERT_TRUE(again.estimated());
  EXPECT_EQ(again.scan_index, 0u);
  expect_identical(first, again.estimate, 0);
}

}  // namespace
}  // namespace rave
