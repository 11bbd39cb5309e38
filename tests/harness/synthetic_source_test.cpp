#include "rave/io/synthetic_source.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"
#include "tests/harness/input_error.hpp"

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
      const Eigen::Vector3d r =
          Eigen::Vector3d(scans[k].x[i], scans[k].y[i], scans[k].z[i]).normalized();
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
  const auto scans =
      read_all(*open_source("synthetic:vehicle_urban_3d:scans=2,detections=50,outliers=0"));
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 50u);
  for (int8_t l : scans[0].label) EXPECT_EQ(l, 1);
}

TEST(SyntheticSource, BadSpecsNameTheProblem) {
  const auto message = [](const std::string& spec) {
    return test::input_error_of([&] { open_source(spec); }, "no error");
  };
  const std::pair<const char*, const char*> cases[] = {
      {"synthetic:mars_rover",
       "unknown synthetic scenario 'mars_rover', expected one of handheld_indoor_3d"},
      {"synthetic:automotive_2d:speed=3", "unknown key 'speed'"},
      {"synthetic:automotive_2d:scans=x",
       "key 'scans': expected a whole number from 0 to 4294967295, found 'x'"},
      {"synthetic:automotive_2d:scans=99999999999",
       "key 'scans': expected a whole number from 0 to 4294967295, found '99999999999'"},
      {"synthetic:automotive_2d:seed=-1",
       "key 'seed': expected a whole number from 0 to 18446744073709551615, found '-1'"},
      {"synthetic:automotive_2d:outliers=0.1x", "key 'outliers': expected a number, found '0.1x'"},
      {"synthetic:automotive_2d:outliers=1.5", "expected a fraction in [0, 1)"},
      {"synthetic:automotive_2d:scans", "expected key=value"},
  };
  for (const auto& [spec, expected] : cases) {
    EXPECT_THAT(message(spec), ::testing::HasSubstr(expected)) << spec;
  }
}

// --- The hard scenarios -----------------------------------------------------------------------

const std::vector<std::string> kHard{"hard_handheld_3d", "hard_vehicle_3d", "hard_crowd_3d",
                                     "hard_automotive_2d"};

TEST(SyntheticScenes, EachHasAtLeast400ScansByDefault) {
  for (const std::string& name : kHard) {
    EXPECT_GE(synthetic_scan_count(parse_synthetic_spec("synthetic:" + name)), 400u) << name;
  }
}

// A few percent of the scans are captured: one coherent mover holds more than half of them.
TEST(SyntheticScenes, AFewPercentOfScansHaveAMajorityMover) {
  for (const std::string& name : kHard) {
    const SyntheticSequence sequence = parse_synthetic_spec("synthetic:" + name);
    const uint32_t n = synthetic_scan_count(sequence);
    uint32_t captured = 0, with_movers = 0, longest_run = 0, run = 0;
    for (uint32_t k = 0; k < n; ++k) {
      double stamp = 0.0;
      const synthetic::SceneSpec spec = synthetic_scene_spec(sequence, k, stamp);
      const bool majority = std::any_of(spec.movers.begin(), spec.movers.end(),
                                        [](const synthetic::Mover& m) { return m.share > 0.5; });
      captured += majority;
      with_movers += !spec.movers.empty();
      run = majority ? run + 1 : 0;
      longest_run = std::max(longest_run, run);
    }
    const double rate = static_cast<double>(captured) / n;
    EXPECT_GE(rate, 0.01) << name;
    EXPECT_LE(rate, 0.06) << name;
    EXPECT_LE(longest_run, 3u) << name;  // an object passing by, not a second scene
    EXPECT_GT(with_movers, n / 2) << name;
  }
}

// Errors in the variables: the Doppler follows the true direction, the position reports one off
// by the configured angular noise; with the true angles the residual is the Doppler noise alone.
TEST(SyntheticScenes, AngularNoiseIsInTheReportedDirection) {
  const SyntheticSequence sequence = parse_synthetic_spec("synthetic:hard_vehicle_3d");
  double az_sq = 0, el_sq = 0, true_sq = 0, reported_sq = 0;
  std::size_t n = 0;
  for (uint32_t k = 100; k < 600; k += 8) {
    double stamp = 0.0;
    const synthetic::SceneSpec spec = synthetic_scene_spec(sequence, k, stamp);
    const synthetic::SceneScan scene = synthetic::make_scene_scan(spec);
    const Scan& s = scene.labeled.scan;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (scene.origin[i] != synthetic::Origin::static_scene) continue;
      const Eigen::Vector3d reported = Eigen::Vector3d(s.x[i], s.y[i], s.z[i]).normalized();
      const double az = std::atan2(reported.y(), reported.x()) - scene.azimuth_error[i];
      const double el = std::asin(reported.z()) - scene.elevation_error[i];
      const Eigen::Vector3d truth(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
      true_sq += std::pow(s.doppler[i] + truth.dot(spec.velocity), 2);
      reported_sq += std::pow(s.doppler[i] + reported.dot(spec.velocity), 2);
      az_sq += scene.azimuth_error[i] * scene.azimuth_error[i];
      el_sq += scene.elevation_error[i] * scene.elevation_error[i];
      ++n;
    }
  }
  const double deg = std::numbers::pi / 180.0;
  ASSERT_GT(n, 5000u);
  EXPECT_NEAR(std::sqrt(az_sq / n), 1.0 * deg, 0.05 * deg);  // the table: 1 deg, 1 deg
  EXPECT_NEAR(std::sqrt(el_sq / n), 1.0 * deg, 0.05 * deg);
  EXPECT_NEAR(std::sqrt(true_sq / n), 0.1, 0.005);   // the Doppler noise
  EXPECT_GT(std::sqrt(reported_sq / n), 1.3 * 0.1);  // at speed the angle noise dominates
}

TEST(SyntheticScenes, OutliersHaveLowerSnrThanStatics) {
  for (const char* name : {"hard_handheld_3d", "hard_vehicle_3d", "hard_crowd_3d"}) {
    double sum[3] = {0, 0, 0}, count[3] = {0, 0, 0};  // static, mover, ghost
    const SyntheticSequence sequence = parse_synthetic_spec("synthetic:" + std::string(name));
    for (uint32_t k = 0; k < 100; ++k) {
      double stamp = 0.0;
      const synthetic::SceneScan scene =
          synthetic::make_scene_scan(synthetic_scene_spec(sequence, k, stamp));
      for (std::size_t i = 0; i < scene.origin.size(); ++i) {
        const int kind = scene.origin[i] == synthetic::Origin::static_scene ? 0
                         : scene.origin[i] == synthetic::Origin::ghost      ? 2
                                                                            : 1;
        sum[kind] += scene.labeled.scan.snr[i];
        ++count[kind];
      }
    }
    const double statics = sum[0] / count[0], movers = sum[1] / count[1],
                 ghosts = sum[2] / count[2];
    EXPECT_GT(statics, movers + 3.0) << name;
    EXPECT_GT(movers, ghosts + 2.0) << name;
  }
}

// Motion a tracker can follow honestly: smooth (bounded acceleration), with stops and starts for
// the handheld, and up to 15 m/s for the vehicle.
TEST(SyntheticScenes, MotionIsSmoothWithStopsAndTheVehicleReachesSpeed) {
  const auto truth = [](const std::string& spec) { return *open_source(spec)->truth(); };
  const std::vector<TruthSample> handheld = truth("synthetic:hard_handheld_3d");
  double max_acceleration = 0.0;
  uint32_t stopped = 0;
  for (std::size_t k = 1; k < handheld.size(); ++k) {
    const double dt = handheld[k].stamp - handheld[k - 1].stamp;
    max_acceleration =
        std::max(max_acceleration, (handheld[k].velocity - handheld[k - 1].velocity).norm() / dt);
    stopped += handheld[k].velocity.norm() < 0.05;
  }
  EXPECT_LT(max_acceleration, 3.0);
  EXPECT_GT(max_acceleration, 0.5);
  EXPECT_GT(stopped, 10u);
  EXPECT_LT(stopped, handheld.size() / 2);
  double top_speed = 0.0;
  for (const TruthSample& t : truth("synthetic:hard_vehicle_3d"))
    top_speed = std::max(top_speed, t.velocity.norm());
  EXPECT_GT(top_speed, 12.0);
  EXPECT_LT(top_speed, 15.1);
  for (const TruthSample& t : truth("synthetic:hard_automotive_2d")) EXPECT_EQ(t.velocity.z(), 0.0);
}

TEST(SyntheticScenes, OutliersKeyLeavesGhostsOnly) {
  const auto scans = read_all(*open_source("synthetic:hard_crowd_3d:scans=5,outliers=0"));
  for (const Scan& s : scans) {
    for (int8_t l : s.label) EXPECT_EQ(l, 1);
  }
}

}  // namespace
}  // namespace rave::io
