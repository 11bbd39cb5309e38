#include <gtest/gtest.h>

#include <cmath>

#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/io/synthetic_source.hpp"

namespace rave::io {
namespace {

TEST(SyntheticSource, EveryScenarioOpensWithLabelsAndTruthPerScan) {
  for (const std::string& name : synthetic_scenario_names()) {
    const auto source = open_source("synthetic:" + name + ":scans=12");
    const std::vector<Scan> scans = read_all(*source);
    ASSERT_EQ(scans.size(), 12u) << name;
    ASSERT_NE(source->truth(), nullptr) << name;
    ASSERT_EQ(source->truth()->size(), 12u) << name;
    for (std::size_t k = 0; k < scans.size(); ++k) {
      EXPECT_TRUE(scans[k].has_labels()) << name;
      EXPECT_EQ(scans[k].label.size(), scans[k].size()) << name;
      EXPECT_DOUBLE_EQ(scans[k].stamp, (*source->truth())[k].stamp) << name;
      if (k > 0) {
        EXPECT_GT(scans[k].stamp, scans[k - 1].stamp) << name;
      }
    }
  }
}

TEST(SyntheticSource, InliersFitTheTruthWithinTheNoise) {
  const auto source = open_source("synthetic:vehicle_urban_3d:scans=5,seed=3");
  const std::vector<Scan> scans = read_all(*source);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const Eigen::Vector3d v = (*source->truth())[k].velocity;
    for (std::size_t i = 0; i < scans[k].size(); ++i) {
      if (scans[k].label[i] != 1) continue;
      const Eigen::Vector3d r = Eigen::Vector3d(scans[k].x[i], scans[k].y[i], scans[k].z[i]).normalized();
      EXPECT_NEAR(scans[k].doppler[i], -r.dot(v), 0.08 * 6);  // 6 sigma of the scenario's noise
    }
  }
}

TEST(SyntheticSource, SameSpecSameBitsOtherSeedOtherScans) {
  const auto a = read_all(*open_source("synthetic:handheld_indoor_3d:scans=3,seed=9"));
  const auto b = read_all(*open_source("synthetic:handheld_indoor_3d:scans=3,seed=9"));
  const auto c = read_all(*open_source("synthetic:handheld_indoor_3d:scans=3,seed=10"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].doppler, b[k].doppler);
    EXPECT_EQ(a[k].x, b[k].x);
  }
  EXPECT_NE(a[0].doppler, c[0].doppler);
}

TEST(SyntheticSource, TwoDimensionalScenarioHasZeroZAndNoSnr) {
  const auto scans = read_all(*open_source("synthetic:automotive_2d:scans=4"));
  for (const Scan& s : scans) {
    EXPECT_FALSE(s.has_snr());
    for (double z : s.z) EXPECT_EQ(z, 0.0);
  }
}

TEST(SyntheticSource, CrowdMoverDominatesTheLastQuarterOfEachHundredScans) {
  const auto scans = read_all(*open_source("synthetic:crowd_mover_3d:scans=100,detections=200"));
  const auto outlier_share = [](const Scan& s) {
    double moving = 0;
    for (int8_t l : s.label) moving += l == 0;
    return moving / static_cast<double>(s.size());
  };
  EXPECT_NEAR(outlier_share(scans[10]), 0.3, 0.01);
  EXPECT_NEAR(outlier_share(scans[80]), 0.6, 0.01);
}

TEST(SyntheticSource, KeysOverrideTheScenario) {
  const auto scans = read_all(*open_source("synthetic:vehicle_urban_3d:scans=2,detections=50,outliers=0"));
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 50u);
  for (int8_t l : scans[0].label) EXPECT_EQ(l, 1);
}

TEST(SyntheticSource, BadSpecsNameTheProblem) {
  const auto message = [](const std::string& spec) {
    try {
      open_source(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("synthetic:mars_rover").find("unknown synthetic scenario 'mars_rover', expected one of "
                                                 "handheld_indoor_3d"),
            std::string::npos);
  EXPECT_NE(message("synthetic:automotive_2d:speed=3").find("unknown key 'speed'"), std::string::npos);
  EXPECT_NE(message("synthetic:automotive_2d:scans=x").find("key 'scans': expected a number, found 'x'"),
            std::string::npos);
  EXPECT_NE(message("synthetic:automotive_2d:outliers=1.5").find("expected a fraction in [0, 1)"),
            std::string::npos);
  EXPECT_NE(message("synthetic:automotive_2d:scans").find("expected key=value"), std::string::npos);
}

}  // namespace
}  // namespace rave::io
