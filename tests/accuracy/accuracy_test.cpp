// Regression accuracy: fixed pipelines on fixed synthetic seeds and on the recorded excerpt
// tests/data/radarscenes_108_radar3_excerpt, against the committed tests/accuracy/baseline.csv.
//
// A case fails when, for an observable axis, RMSE > baseline x (1 + kRelativeTolerance) +
// kAbsoluteTolerance, or when its coverage drops by more than kCoverageTolerance. Getting better
// never fails, but leaves the baseline stale: refresh it with tools/update_accuracy_baseline.sh
// (which sets RAVE_UPDATE_ACCURACY_BASELINE to the file to write) and review the diff.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <ostream>
#include <sstream>

#include "bundled_registry.hpp"
#include "rave/config.hpp"
#include "rave/eval.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/io/csv.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave {
namespace {

namespace fs = std::filesystem;

constexpr double kRelativeTolerance = 0.10;   // 10 % of the baseline RMSE
constexpr double kAbsoluteTolerance = 0.002;  // + 2 mm/s: RMSEs near 0 do not fail on noise
constexpr double kCoverageTolerance = 0.02;

const fs::path kBaseline = fs::path(RAVE_SOURCE_DIR) / "tests/accuracy/baseline.csv";
const fs::path kExcerpt = fs::path(RAVE_TEST_DATA_DIR) / "radarscenes_108_radar3_excerpt/scans.csv";

struct Case {
  std::string pipeline;  // configs/experiments/pipelines/<pipeline>.toml
  std::string sequence;  // a name for the baseline
  std::string path;      // what open_source reads
};

// Names the case in ctest's listing instead of gtest's byte dump.
void PrintTo(const Case& c, std::ostream* os) { *os << c.pipeline << " on " << c.path; }

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* pipeline :
       {"ransac_ls", "ransac_bfgs_cauchy", "mlesac_ls", "gnc_ls", "plain_ransac_ls"}) {
    for (const char* scenario :
         {"handheld_indoor_3d", "vehicle_urban_3d", "crowd_mover_3d", "automotive_2d"}) {
      out.push_back({pipeline, std::string(scenario) + "_seed11",
                     std::string("synthetic:") + scenario + ":scans=120,seed=11"});
    }
    out.push_back({pipeline, "radarscenes_108_radar3_excerpt", kExcerpt.string()});
  }
  return out;
}

struct Measured {
  Eigen::Vector3d rmse;
  double coverage;
};

Measured measure(const Case& c) {
  const Config config = load_config(fs::path(RAVE_SOURCE_DIR) / "configs/experiments/pipelines" /
                                    (c.pipeline + ".toml"));
  Pipeline pipeline(config, test::bundled_registry());
  const auto source = io::open_source(c.path);
  const SequenceRun run = run_sequence(pipeline, *source);
  if (!run.has_truth) throw InputError(c.path + ": expected ground truth, found none");
  return {run.score.errors.rmse, run.score.coverage};
}

std::map<std::string, Measured> read_baseline() {
  std::map<std::string, Measured> rows;
  io::CsvReader csv(kBaseline);
  const int p = csv.require("pipeline"), q = csv.require("sequence"), x = csv.require("rmse_vx"),
            y = csv.require("rmse_vy"), z = csv.require("rmse_vz"), cov = csv.require("coverage");
  while (csv.next_row()) {
    const std::string vz(csv.field(z));
    rows[std::string(csv.field(p)) + "," + std::string(csv.field(q))] = {
        {csv.finite_number(x), csv.finite_number(y), vz.empty() ? NAN : csv.finite_number(z)},
        csv.finite_number(cov)};
  }
  return rows;
}

std::string format(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.5f", v);
  return buffer;
}

class Accuracy : public testing::TestWithParam<Case> {};

TEST_P(Accuracy, RmseWithinToleranceOfBaseline) {
  const Case& c = GetParam();
  if (c.path == kExcerpt.string() && !fs::exists(kExcerpt)) GTEST_SKIP() << "missing " << kExcerpt;
  const Measured m = measure(c);
  const std::string key = c.pipeline + "," + c.sequence;
  if (const char* update = std::getenv("RAVE_UPDATE_ACCURACY_BASELINE")) {
    // Baseline update mode (tools/update_accuracy_baseline.sh): append this case's row.
    static std::mutex mutex;
    const std::lock_guard lock(mutex);
    std::ofstream(update, std::ios::app)
        << key << ',' << format(m.rmse.x()) << ',' << format(m.rmse.y()) << ','
        << format(m.rmse.z()) << ',' << format(m.coverage) << '\n';
    return;
  }
  ASSERT_TRUE(fs::exists(kBaseline))
      << "missing " << kBaseline << "; create it with tools/update_accuracy_baseline.sh";
  const auto baseline = read_baseline();
  const auto it = baseline.find(key);
  ASSERT_NE(it, baseline.end()) << "no baseline row for " << key << " in " << kBaseline
                                << "; add it with tools/update_accuracy_baseline.sh";
  const Measured& b = it->second;
  const char* axes[] = {"vx", "vy", "vz"};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(b.rmse(k))) {
      EXPECT_FALSE(std::isfinite(m.rmse(k))) << key << ": " << axes[k] << " became observable";
      continue;
    }
    const double limit = b.rmse(k) * (1.0 + kRelativeTolerance) + kAbsoluteTolerance;
    EXPECT_LE(m.rmse(k), limit) << key << ": RMSE " << axes[k] << " " << m.rmse(k)
                                << " m/s, baseline " << b.rmse(k) << " (limit " << limit << ")";
  }
  EXPECT_GE(m.coverage, b.coverage - kCoverageTolerance)
      << key << ": coverage " << m.coverage << ", baseline " << b.coverage;
}

INSTANTIATE_TEST_SUITE_P(Fixed, Accuracy, testing::ValuesIn(cases()),
                         [](const testing::TestParamInfo<Case>& info) {
                           return info.param.pipeline + "__" + info.param.sequence;
                         });

}  // namespace
}  // namespace rave
