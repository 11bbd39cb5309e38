#include "rave/experiment/reports.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using ::testing::HasSubstr;
namespace ex = rave::experiment;

namespace {

ex::Experiment two_by_one() {
  ex::Experiment e;
  e.file = "/x/exp.toml";
  e.pipelines = {{"a", "A", {}}, {"b", "B", {}}};
  e.sequences = {{"s", "/x/s.csv", {}}};
  e.tables = {{"t", "Title", {0, 1}, {0}}};
  return e;
}

ex::CellResult cell(std::size_t pipeline, double rmse_x, double rmse_y) {
  ex::CellResult r;
  r.cell = {pipeline, 0};
  r.scans = 10;
  r.detections = 100;
  r.has_truth = true;
  r.score.truth_rows = 10;
  r.score.estimates = 10;
  r.score.emitted = r.score.ok = r.score.scored = 8;
  r.score.failed = 2;
  r.score.coverage = 0.8;
  r.score.errors.rmse = {rmse_x, rmse_y, NAN};  // 2-D: vz not observable
  r.score.errors.mae = {0.01, 0.02, NAN};
  r.score.speed_rmse = 0.05;
  r.timing = {12.0, 20.0, 13.5};
  r.wall_seconds = 0.25;
  r.estimates_file = "estimates/x.csv";
  return r;
}

}  // namespace

TEST(Reports, CsvRowHasEveryColumnAndEmptyMissingValues) {
  const ex::Experiment e = two_by_one();
  const std::vector<ex::CellResult> cells = {cell(0, 0.1, 0.2)};
  const std::string csv = ex::results_csv({e, cells, {true}, 1.0, 2});
  EXPECT_THAT(csv, HasSubstr("\na,s,10,100,10,8,8,0,0,2,8,0.8000,0.100000,0.200000,,0.010000,"
                             "0.020000,,0.050000,12.00,20.00,13.50,,,0.250,estimates/x.csv\n"));
}

TEST(Reports, JsonWritesNullForMissingAndNamesTheTruthFile) {
  const ex::Experiment e = two_by_one();
  std::vector<ex::CellResult> cells = {cell(0, 0.1, 0.2)};
  cells[0].inliers.labelled = true;
  cells[0].inliers.true_positives = 3;
  cells[0].inliers.false_positives = 1;
  const std::string json = ex::results_json({e, cells, {true}, 1.0, 2});
  EXPECT_THAT(json, HasSubstr("\"rmse\": [0.1, 0.2, null]"));
  EXPECT_THAT(json, HasSubstr("\"inlier_precision\": 0.75, \"inlier_recall\": 1"));
  EXPECT_THAT(json, HasSubstr("\"truth\": \"truth/s.csv\""));
  const std::string without = ex::results_json({e, cells, {false}, 1.0, 2});
  EXPECT_THAT(without, HasSubstr("\"truth\": null"));
}

TEST(Reports, MarkdownBoldsTheBestPerAxisAndSaysNaForMissing) {
  const ex::Experiment e = two_by_one();
  std::vector<ex::CellResult> cells = {cell(0, 0.1, 0.3), cell(1, 0.2, 0.25)};
  const std::string md = ex::results_markdown({e, cells, {true}, 1.0, 2});
  EXPECT_THAT(md, HasSubstr("## Title\n\n| pipeline | s |\n|---|---|\n"));
  EXPECT_THAT(md, HasSubstr("| A | **0.100** / 0.300 |\n| B | 0.200 / **0.250** |\n"));
  // No labels: precision and recall are n/a.
  EXPECT_THAT(md, HasSubstr("| A | s | 10 | 0.800 | 0.010 / 0.020 | 12.0 | 20.0 | n/a | n/a |"));
  cells[1].has_truth = false;
  const std::string no_truth = ex::results_markdown({e, cells, {true}, 1.0, 2});
  EXPECT_THAT(no_truth, HasSubstr("| B | n/a |\n"));
}

namespace {

// Two pipelines x one sequence, two seeds each, compared with pipeline 0 (the baseline); per
// scan |e| of 200 scans: the baseline 0.10 +- 0.02, pipeline 1 about half of it.
struct SeededCase {
  ex::Experiment experiment = two_by_one();
  std::vector<ex::CellResult> cells;

  SeededCase() {
    experiment.seeded = experiment.statistics = true;
    experiment.pipelines[0].seeds = experiment.pipelines[1].seeds = 2;
    experiment.pipelines[1].sweep_values = {{"rejector.inlier_threshold", "0.1"}};
    experiment.sweep_keys = {"rejector.inlier_threshold"};
    experiment.tables[0].baseline = 0;
    for (std::size_t p = 0; p < 2; ++p) {
      for (std::size_t seed = 0; seed < 2; ++seed) {
        ex::CellResult r = cell(p, 0.1, 0.2);
        r.cell.seed_index = seed;
        r.cell.seed = 100 + seed;
        for (int k = 0; k < 200; ++k) {
          const double base = 0.1 + 0.02 * std::sin(0.3 * k + static_cast<double>(seed));
          r.error_norms.push_back(p == 0 ? base : 0.5 * base);
        }
        r.error_norms[5] = p == 0 ? 0.5 : NAN;  // one catastrophic scan of the baseline
        cells.push_back(r);
      }
    }
  }
};

}  // namespace

TEST(Reports, SeedsAndSweepsAddColumnsOnlyWhenUsed) {
  const SeededCase c;
  const std::string csv = ex::results_csv({c.experiment, c.cells, {true}, 1.0, 2});
  EXPECT_THAT(csv, HasSubstr(",estimates,seed_index,seed,rejector.inlier_threshold,"
                             "error_norm_rmse,catastrophic_rate\n"));
  EXPECT_THAT(csv, HasSubstr("estimates/x.csv,1,101,,"));  // the baseline sweeps nothing
  EXPECT_THAT(csv, HasSubstr("estimates/x.csv,0,100,0.1,"));
  ex::Experiment swept = c.experiment;
  swept.pipelines[1].name = "b[x=1,y=2]";  // a sweep's name has commas: quoted
  EXPECT_THAT(ex::results_csv({swept, c.cells, {true}, 1.0, 2}), HasSubstr("\n\"b[x=1,y=2]\",s,"));
  // Catastrophic: 1 of 200 scans above 0.3 m/s for the baseline.
  EXPECT_THAT(csv, HasSubstr(",0.005000\n"));
  const std::string json = ex::results_json({c.experiment, c.cells, {true}, 1.0, 2});
  EXPECT_THAT(json, HasSubstr("\"seed_index\": 1, \"seed\": 101"));
  EXPECT_THAT(json, HasSubstr("\"sweep\": {\"rejector.inlier_threshold\": \"0.1\"}"));
}

TEST(Reports, StatisticsMarkASignificantlyBetterPipeline) {
  SeededCase c;
  c.cells[2].error_norms[7] = NAN;  // B's seed 0 misses scan 7, seed 1 scores it: still paired
  const std::string md = ex::results_markdown({c.experiment, c.cells, {true}, 1.0, 2});
  EXPECT_THAT(md, HasSubstr("### Title: intervals"));
  EXPECT_THAT(md, HasSubstr("lower / higher than the baseline A"));
  EXPECT_THAT(md, HasSubstr("] ▼ |"));  // B's RMSE is about half the baseline's
  EXPECT_THAT(md, HasSubstr("| A | baseline |"));
  EXPECT_THAT(md, HasSubstr("| A | 0.50 |\n| B | 0.00 |\n"));  // catastrophic rates [%]
  EXPECT_THAT(md, HasSubstr("| s (seed 1) |"));
  const std::string stats = ex::results_statistics_csv({c.experiment, c.cells, {true}, 1.0, 2});
  EXPECT_THAT(stats, HasSubstr("table,pipeline,sequence,rejector.inlier_threshold,seeds,"));
  EXPECT_THAT(stats, HasSubstr("\nt,a,s,,2,"));
  EXPECT_THAT(stats, HasSubstr(",baseline,,,,,,,\n"));
  EXPECT_THAT(stats, HasSubstr("\nt,b,s,0.1,2,"));
  EXPECT_THAT(stats, HasSubstr(",a,199,"));  // scan 5 is scored by no seed of B
  EXPECT_THAT(stats, HasSubstr(",-1\n"));    // significantly lower
}

TEST(Reports, TheMainTableShowsTheMeanOverSeeds) {
  SeededCase c;
  c.cells[0].score.errors.rmse = {0.1, 0.4, NAN};
  c.cells[1].score.errors.rmse = {0.3, 0.2, NAN};
  const std::string md = ex::results_markdown({c.experiment, c.cells, {true}, 1.0, 2});
  EXPECT_THAT(md, HasSubstr("| A | 0.200 / 0.300 |"));
}
