// The host's own pipeline stages: gate, zero-velocity detection, feasibility filter.
#include <gtest/gtest.h>

#include <cmath>

#include "rave/pipeline/feasibility_filter.hpp"
#include "rave/pipeline/gate.hpp"
#include "rave/pipeline/zero_velocity.hpp"

namespace {

rave::Scan scan_of(std::vector<std::array<double, 5>> rows) {
  rave::Scan s;
  for (const auto& r : rows) {
    s.x.push_back(r[0]);
    s.y.push_back(r[1]);
    s.z.push_back(r[2]);
    s.doppler.push_back(r[3]);
    s.snr.push_back(r[4]);
  }
  return s;
}

}  // namespace

TEST(Gate, KeepsDetectionsInsideEveryLimit) {
  const rave::Scan s = scan_of({{10, 0, 0, 1, 20},   // kept
                                {0.5, 0, 0, 1, 20},  // too close
                                {200, 0, 0, 1, 20},  // too far
                                {-10, 1, 0, 1, 20},  // behind: azimuth ~174 deg
                                {10, 0, 10, 1, 20},  // elevation 45 deg
                                {10, 1, 0, 1, 3}});  // SNR too low
  rave::GateOptions o;
  o.min_range = 1.0;
  o.max_range = 100.0;
  o.max_azimuth_deg = 90.0;
  o.max_elevation_deg = 30.0;
  o.min_snr = 5.0;
  rave::Scan kept;
  std::vector<uint32_t> index;
  rave::gate_scan(s, o, kept, index);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(index[0], 0u);
  EXPECT_FALSE(kept.has_labels());
}

TEST(Gate, DefaultsKeepEverything) {
  const rave::Scan s = scan_of({{10, 0, 0, 1, 20}, {-10, 1, 5, 1, -40}, {1e5, 0, 0, 1, 0}});
  rave::Scan kept;
  std::vector<uint32_t> index;
  rave::gate_scan(s, rave::GateOptions{}, kept, index);
  EXPECT_EQ(kept.size(), 3u);
}

TEST(ZeroVelocity, MedianBelowThresholdAndFewMovers) {
  rave::ZeroVelocityOptions o;
  std::vector<double> scratch;
  // 8 detections: 2 movers (25 %) and a median |doppler| of 0.01: standing still.
  const std::vector<double> still = {0.01, -0.01, 0.0, 0.02, -0.02, 0.01, 3.0, -2.0};
  EXPECT_TRUE(rave::is_standstill(still, o, std::nullopt, scratch));
  // 3 movers of 8 (37.5 %): moving, although the median is small.
  const std::vector<double> movers = {0.01, -0.01, 0.0, 0.02, -0.02, 1.0, 3.0, -2.0};
  EXPECT_FALSE(rave::is_standstill(movers, o, std::nullopt, scratch));
  // A moving radar.
  const std::vector<double> moving = {1.0, 1.2, -0.8, 2.0};
  EXPECT_FALSE(rave::is_standstill(moving, o, std::nullopt, scratch));
}

TEST(ZeroVelocity, FastPriorVetoesAStandstillOnlyWhenEnabled) {
  rave::ZeroVelocityOptions o;
  std::vector<double> scratch;
  const std::vector<double> still = {0.01, -0.01, 0.0, 0.02};
  EXPECT_TRUE(rave::is_standstill(still, o, 15.0, scratch));
  o.max_prior_speed = 2.0;
  EXPECT_FALSE(rave::is_standstill(still, o, 15.0, scratch));
  EXPECT_TRUE(rave::is_standstill(still, o, 1.0, scratch));
  o.enabled = false;
  EXPECT_FALSE(rave::is_standstill(still, o, std::nullopt, scratch));
}

TEST(FeasibilityFilter, OnlyAccelerationIsTestedWhileTheWindowFills) {
  rave::FeasibilityFilter f(rave::FilterOptions{});
  EXPECT_TRUE(f.accept(0.0, {10, 0, 0}));
  // 5 m/s in 0.1 s = 50 m/s^2: refused.
  EXPECT_FALSE(f.accept(0.1, {15, 0, 0}));
  // 0.5 m/s in 0.2 s since the last accepted = 2.5 m/s^2: accepted.
  EXPECT_TRUE(f.accept(0.2, {10.5, 0, 0}));
  ASSERT_TRUE(f.last().has_value());
  EXPECT_DOUBLE_EQ(f.last()->x(), 10.5);
}

TEST(FeasibilityFilter, NormDeviationFromTheWindowMeanOnceFull) {
  rave::FilterOptions o;
  o.max_acceleration = 1e9;  // isolate the norm test
  rave::FeasibilityFilter f(o);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(f.accept(0.1 * k, {10, 0, 0}));
  EXPECT_FALSE(f.accept(0.5, {18, 0, 0}));  // |10 - 18| = 8 >= 7.5
  EXPECT_TRUE(f.accept(0.6, {17, 0, 0}));   // 7 < 7.5
}

TEST(FeasibilityFilter, ARefusedEstimateIsRecoveredFromAsTimePasses) {
  // The acceleration test divides by the time since the last *accepted* estimate, so a filter
  // that refused a true jump accepts it once enough time has passed.
  rave::FeasibilityFilter f(rave::FilterOptions{});
  EXPECT_TRUE(f.accept(0.0, {0, 0, 0}));
  EXPECT_FALSE(f.accept(0.1, {3, 0, 0}));
  EXPECT_TRUE(f.accept(0.4, {3, 0, 0}));
}

TEST(FeasibilityFilter, DisabledAcceptsEverything) {
  rave::FilterOptions o;
  o.enabled = false;
  rave::FeasibilityFilter f(o);
  EXPECT_TRUE(f.accept(0.0, {0, 0, 0}));
  EXPECT_TRUE(f.accept(0.1, {100, 0, 0}));
}
