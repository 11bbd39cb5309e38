#include "rave/experiment/runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rave/error.hpp"
#include "tests/harness/file_bytes.hpp"

namespace ex = rave::experiment;

namespace {

using rave::test::without_runtime;

ex::Experiment experiment() {
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  return ex::parse_experiment(
      "[[pipeline]]\nname = \"ransac\"\nconfig = \"" + config +
          "\"\n"
          "[[pipeline]]\nname = \"no filter\"\nconfig = \"" +
          config +
          "\"\nfilter = false\n"
          "[[sequence]]\nname = \"short\"\npath = \"synthetic:automotive_2d:scans=10,seed=2\"\n"
          "[[sequence]]\nname = \"long\"\npath = \"synthetic:vehicle_urban_3d:scans=30\"\n"
          "[[table]]\nname = \"one\"\npipelines = [\"ransac\"]\nsequences = [\"long\"]\n"
          "[[table]]\nname = \"two\"\nsequences = [\"long\", \"short\"]\n",
      "/x/exp.toml", ex::Sequences::required);
}

}  // namespace

TEST(Runner, CellsAreTheTablesUnionInPipelineSequenceOrder) {
  const auto cells = ex::cells_of(experiment());
  const std::vector<ex::Cell> expected = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  EXPECT_EQ(cells, expected);
  EXPECT_EQ(ex::estimates_file_of(experiment(), {1, 0}), "estimates/no_filter__short.csv");
}

TEST(Runner, ResultsDoNotDependOnThreadsOrOrder) {
  const ex::Experiment e = experiment();
  rave::PluginRegistry registry;
  ex::load_plugins(e, registry);
  std::vector<ex::LoadedSequence> sequences;
  for (const auto& s : e.sequences) sequences.push_back(ex::load_sequence(s));
  EXPECT_EQ(sequences[1].scans.size(), 30u);
  const auto cells = ex::cells_of(e);
  std::vector<std::size_t> done_counts;
  const auto one = ex::run_cells(cells, e, sequences, registry, 1,
                                 [&](ex::CellResult& r, std::size_t done, std::size_t total) {
                                   EXPECT_EQ(total, 4u);
                                   EXPECT_FALSE(r.estimates_csv.empty());
                                   done_counts.push_back(done);
                                 });
  EXPECT_EQ(done_counts, (std::vector<std::size_t>{1, 2, 3, 4}));
  const auto two = ex::run_cells(cells, e, sequences, registry, 2);
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(one[i].cell, cells[i]);
    EXPECT_EQ(two[i].cell, cells[i]);
    EXPECT_EQ(one[i].scans, e.sequences[cells[i].sequence].name == "long" ? 30u : 10u);
    EXPECT_EQ(one[i].score.errors.rmse.head<2>(), two[i].score.errors.rmse.head<2>());
    EXPECT_EQ(without_runtime(one[i].estimates_csv), without_runtime(two[i].estimates_csv));
    EXPECT_EQ(one[i].score.ok, two[i].score.ok);
    // A lone cell run gives the same as inside the pool.
    const ex::CellResult alone =
        ex::run_cell(cells[i], {e, sequences[cells[i].sequence], registry});
    EXPECT_EQ(without_runtime(alone.estimates_csv), without_runtime(one[i].estimates_csv));
  }
}

TEST(Runner, ParallelForRunsEveryItemAndRethrowsTheFirstFailure) {
  std::atomic<int> sum{0};
  ex::parallel_for(100, 2, [&](std::size_t i) { sum += static_cast<int>(i); });
  EXPECT_EQ(sum, 4950);
  EXPECT_THROW(ex::parallel_for(10, 2,
                                [](std::size_t i) {
                                  if (i == 3) throw rave::InputError("item 3");
                                }),
               rave::InputError);
}

TEST(Runner, MissingSequenceFileIsAnInputError) {
  EXPECT_THROW(ex::load_sequence({"gone", "/nonexistent/scans.csv", {}}), rave::InputError);
}

TEST(Runner, SeededCellsRunEachSeedWithItsDerivedSeed) {
  // The paper's RANSAC, whose estimates depend on the seed on these scans; the default's
  // settled modes do not.
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/paper/ransac_ls_filter.toml";
  const ex::Experiment e = ex::parse_experiment(
      "[experiment]\nseeds = 2\nseed = 5\n"
      "[[pipeline]]\nname = \"ransac\"\nconfig = \"" +
          config +
          "\"\n"
          "[[pipeline]]\nname = \"once\"\nconfig = \"" +
          config +
          "\"\nseeds = 1\n"
          "[[sequence]]\nname = \"s\"\npath = \"synthetic:vehicle_urban_3d:scans=20\"\n",
      "/x/exp.toml", ex::Sequences::required);
  const auto cells = ex::cells_of(e);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[1].seed_index, 1u);
  EXPECT_EQ(cells[1].seed, ex::run_seed(e, 1));
  EXPECT_EQ(cells[2].pipeline, 1u);
  EXPECT_EQ(ex::estimates_file_of(e, cells[1]), "estimates/ransac__s__seed1.csv");
  rave::PluginRegistry registry;
  ex::load_plugins(e, registry);
  const ex::LoadedSequence sequence = ex::load_sequence(e.sequences[0]);
  EXPECT_EQ(sequence.oracle.size(), 20u);  // synthetic scans carry labels: an oracle
  const ex::CellResult first = ex::run_cell(cells[0], {e, sequence, registry});
  const ex::CellResult second = ex::run_cell(cells[1], {e, sequence, registry});
  EXPECT_NE(without_runtime(first.estimates_csv), without_runtime(second.estimates_csv));
  ASSERT_EQ(first.error_norms.size(), 20u);
  EXPECT_TRUE(std::isfinite(first.oracle_catastrophic_rate));
  // The same cell twice gives the same bits.
  const ex::CellResult again = ex::run_cell(cells[0], {e, sequence, registry});
  EXPECT_EQ(without_runtime(first.estimates_csv), without_runtime(again.estimates_csv));
}

TEST(Runner, ASweptPluginOptionThePluginRefusesNamesTheSweep) {
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  const ex::Experiment e = ex::parse_experiment(
      "[[sweep]]\nname = \"r\"\nconfig = \"" + config +
          "\"\n"
          "values = { \"rejector.inlier_threshold\" = [0.1, -1] }\n"
          "[[sequence]]\nname = \"s\"\npath = \"synthetic:vehicle_urban_3d:scans=20\"\n",
      "/x/exp.toml", ex::Sequences::required);
  rave::PluginRegistry registry;
  ex::load_plugins(e, registry);
  try {
    ex::check_pipelines(e, registry);
    FAIL() << "expected the ransac plugin to refuse inlier_threshold = -1";
  } catch (const rave::InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("/x/exp.toml:4: [[sweep]] 1: pipeline 'r[inlier_threshold=-1]': "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("inlier_threshold"), std::string::npos) << message;
    EXPECT_EQ(message.find(":0:"), std::string::npos) << message;
  }
}
