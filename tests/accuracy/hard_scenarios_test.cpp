// Issue 10's targets on the hard synthetic scenarios (rave/io/synthetic_source.cpp,
// kSceneScenarios; fixed seeds, >= 400 scans each): configs/default.toml against the oracle (LS
// on the truly static detections, rave/eval/oracle.hpp), per-scan and filtered output.
//
// Per scan: RMSE of the error norm <= kPerScanRatio x the oracle's, catastrophic rate (error >
// 0.3 m/s and > 5x the oracle's on that scan) <= 0.2 %, coverage >= 99 %, mean NEES within
// [0.7, 1.5] x dof. Filtered ([selection] output = "filtered"): RMSE <= kFilteredRatio x.
// The numbers of every case are printed; docs/estimators.md ("Hard scenarios") lists them with
// the command that gives them (tools/hard_scenarios.py).
//
// Recorded data (../shared/data, or $RAVE_SHARED_DATA; skipped with the reason when absent: the
// committed excerpts are too short to tell 3 % apart): on radarscenes_108 radar1-4 and every
// radar of nuScenes scenes 0061 and 0103, each axis' RMSE within +3 % (+ 1 mm/s) of
// configs/paper/ransac_ls_filter.toml (the default before issue 10), radar4 <= 0.06 / 0.11 m/s.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bundled_registry.hpp"
#include "rave/config.hpp"
#include "rave/eval/oracle.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave {
namespace {

namespace fs = std::filesystem;

constexpr double kPerScanRatio = 1.15;
constexpr double kFilteredRatio = 1.0;
constexpr double kMaxCatastrophicRate = 0.002;
constexpr double kMinCoverage = 0.99;

io::EstimateRow row_of(const ScanEstimate& e) {
  io::EstimateRow row;
  row.stamp = e.stamp;
  row.status = e.status;
  row.velocity = e.velocity;
  row.vz_observable = e.dimensions == 3;
  for (int k = 0; k < 3; ++k) row.sigma(k) = std::sqrt(e.covariance(k, k));
  if (e.dimensions == 2) row.sigma.z() = NAN;
  return row;
}

struct Scored {
  OracleComparison comparison;
  double coverage = 0.0;
};

Scored score(const Config& config, const std::string& scenario) {
  Pipeline pipeline(config, test::bundled_registry());
  const auto source = io::open_source("synthetic:" + scenario);
  std::vector<io::EstimateRow> estimates, oracle;
  Scan scan;
  std::size_t emitted = 0;
  for (uint64_t k = 0; source->next(scan); ++k) {
    const ScanEstimate e = pipeline.process(scan, k);
    emitted += e.emitted() ? 1 : 0;
    estimates.push_back(row_of(e));
    oracle.push_back(row_of(oracle_estimate(scan)));
  }
  Scored s;
  s.comparison = compare_to_oracle(estimates, oracle, *source->truth());
  s.coverage = static_cast<double>(emitted) / static_cast<double>(estimates.size());
  EXPECT_GE(estimates.size(), 400u) << scenario;
  return s;
}

Config default_config(bool filtered) {
  Config config = load_config(fs::path(RAVE_SOURCE_DIR) / "configs/default.toml");
  if (filtered) config.pipeline.selection.output = OutputKind::filtered;
  return config;
}

void print_row(const std::string& scenario, const char* output, const Scored& s) {
  const OracleComparison& c = s.comparison;
  std::printf("%s %s: ratio %.3f, catastrophic %.2f %%, coverage %.1f %%, NEES %.2f (%d)\n",
              scenario.c_str(), output, c.norm_ratio, 100 * c.catastrophic_rate, 100 * s.coverage,
              c.mean_nees, c.dof);
}

class HardScenario : public testing::TestWithParam<std::string> {};

TEST_P(HardScenario, PerScanOutputNearTheOracle) {
  const Scored s = score(default_config(false), GetParam());
  const OracleComparison& c = s.comparison;
  print_row(GetParam(), "per-scan", s);
  EXPECT_LE(c.norm_ratio, kPerScanRatio);
  EXPECT_LE(c.catastrophic_rate, kMaxCatastrophicRate);
  EXPECT_GE(s.coverage, kMinCoverage);
  EXPECT_GE(c.mean_nees, 0.7 * c.dof);
  EXPECT_LE(c.mean_nees, 1.5 * c.dof);
}

TEST_P(HardScenario, FilteredOutputAtLeastAsGoodAsTheOracle) {
  const Scored s = score(default_config(true), GetParam());
  const OracleComparison& c = s.comparison;
  print_row(GetParam(), "filtered", s);
  EXPECT_LE(c.norm_ratio, kFilteredRatio);
  EXPECT_LE(c.catastrophic_rate, kMaxCatastrophicRate);
  EXPECT_GE(s.coverage, kMinCoverage);
}

EvalSummary recorded(const std::string& config_file, const fs::path& sequence) {
  const Config config = load_config(fs::path(RAVE_SOURCE_DIR) / "configs" / config_file);
  Pipeline pipeline(config, test::bundled_registry());
  const auto source = io::open_source(sequence.string());
  return run_sequence(pipeline, *source).score;
}

class RecordedData : public testing::TestWithParam<std::string> {};

// Coverage is not part of issue 10's recorded target. The default refuses scans that the paper's
// pipeline emits: radarscenes radar4 97.0 % (99.2 %: the truck that fills its view and sparse
// scans at 11-16 m/s), nuScenes 0103 right 98.1 % and front 99.2 % (100 %: a car alongside holds
// most detections). The bound guards those measured values (2.2 points on radar4) with a margin.
TEST_P(RecordedData, NoRegressionAgainstTheDefaultBeforeIssue10) {
  const fs::path sequence = test::shared_data_dir() / GetParam();
  if (!fs::exists(sequence / "scans.csv")) {
    GTEST_SKIP() << "missing " << sequence << " (set RAVE_SHARED_DATA to the shared data)";
  }
  const EvalSummary before = recorded("paper/ransac_ls_filter.toml", sequence);
  const EvalSummary after = recorded("default.toml", sequence);
  std::printf("%s: vx %.4f -> %.4f, vy %.4f -> %.4f, coverage %.3f -> %.3f\n", GetParam().c_str(),
              before.errors.rmse.x(), after.errors.rmse.x(), before.errors.rmse.y(),
              after.errors.rmse.y(), before.coverage, after.coverage);
  for (int k = 0; k < 2; ++k)
    EXPECT_LE(after.errors.rmse(k), 1.03 * before.errors.rmse(k) + 0.001) << k;
  EXPECT_GE(after.coverage, before.coverage - 0.025);
  if (GetParam() == "radarscenes_108/radar4") {
    EXPECT_LE(after.errors.rmse.x(), 0.06);
    EXPECT_LE(after.errors.rmse.y(), 0.11);
  }
}

INSTANTIATE_TEST_SUITE_P(Issue10, RecordedData,
                         testing::Values("radarscenes_108/radar1", "radarscenes_108/radar2",
                                         "radarscenes_108/radar3", "radarscenes_108/radar4",
                                         "nuscenes_0061/front", "nuscenes_0061/left",
                                         "nuscenes_0061/right", "nuscenes_0061/rear_left",
                                         "nuscenes_0061/rear_right", "nuscenes_0103/front",
                                         "nuscenes_0103/left", "nuscenes_0103/right",
                                         "nuscenes_0103/rear_left", "nuscenes_0103/rear_right"),
                         [](const testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& c : name) c = c == '/' ? '_' : c;
                           return name;
                         });

INSTANTIATE_TEST_SUITE_P(Issue10, HardScenario,
                         testing::Values("hard_handheld_3d", "hard_vehicle_3d", "hard_crowd_3d",
                                         "hard_automotive_2d"));

}  // namespace
}  // namespace rave
