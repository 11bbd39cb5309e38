// The cell records, the shard manifest and the assignment of cells to shards.
#include "rave/experiment/cell_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "rave/error.hpp"
#include "rave/experiment/shard.hpp"
#include "tests/harness/file_bytes.hpp"

namespace ex = rave::experiment;
namespace fs = std::filesystem;

namespace {

// pipelines p0..p(P-1), sequences s0..s(S-1), in the order given.
ex::Experiment experiment(const std::vector<std::string>& pipelines,
                          const std::vector<std::string>& sequences) {
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  std::string text;
  for (const auto& p : pipelines)
    text += "[[pipeline]]\nname = \"" + p + "\"\nconfig = \"" + config + "\"\n";
  for (const auto& s : sequences) {
    text += "[[sequence]]\nname = \"" + s + "\"\npath = \"synthetic:automotive_2d:scans=5\"\n";
  }
  return ex::parse_experiment(text, "/x/exp.toml", ex::Sequences::required);
}

ex::CellResult sample_result() {
  ex::CellResult r;
  r.cell = {1, 0};
  r.scans = 42;
  r.detections = 1234;
  r.has_truth = true;
  r.score.truth_rows = 40;
  r.score.ok = 38;
  r.score.coverage = 0.1 + 0.2;  // not a short decimal
  r.score.errors.rmse = {1.0 / 3.0, 2e-17, NAN};
  r.score.errors.mae = {INFINITY, -INFINITY, 5.5};
  r.score.errors.vz_observable = false;
  r.score.speed_rmse = std::nextafter(1.0, 2.0);
  r.timing = {12.5, 99.25, NAN};
  r.inliers.labelled = true;
  r.inliers.true_positives = 7;
  r.wall_seconds = 0.123456789012345678;
  r.estimates_file = "estimates/b__s\"q.csv";
  return r;
}

bool same_bits(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST(CellStore, RecordRoundTripsEveryFigureExactly) {
  const ex::Experiment e = experiment({"a", "b"}, {"s q"});
  const ex::CellResult r = sample_result();
  const std::string text = ex::format_cell_record(e, r, "00ff00ff00ff00ff");
  const ex::StoredCell back = ex::parse_cell_record(e, r.cell, text, "rec.toml");
  EXPECT_EQ(back.hash, "00ff00ff00ff00ff");
  const ex::CellResult& b = back.result;
  EXPECT_EQ(b.cell, r.cell);
  EXPECT_EQ(b.outcome, ex::CellOutcome::ok);
  EXPECT_EQ(b.scans, 42u);
  EXPECT_EQ(b.detections, 1234u);
  EXPECT_EQ(b.score.ok, 38u);
  EXPECT_EQ(b.inliers.true_positives, 7u);
  EXPECT_TRUE(b.inliers.labelled);
  EXPECT_FALSE(b.score.errors.vz_observable);
  EXPECT_EQ(b.estimates_file, r.estimates_file);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(same_bits(b.score.errors.rmse(k), r.score.errors.rmse(k))) << k;
    EXPECT_TRUE(same_bits(b.score.errors.mae(k), r.score.errors.mae(k))) << k;
  }
  EXPECT_EQ(b.score.coverage, r.score.coverage);
  EXPECT_EQ(b.score.speed_rmse, r.score.speed_rmse);
  EXPECT_EQ(b.wall_seconds, r.wall_seconds);
  EXPECT_TRUE(std::isnan(b.timing.mean_us));
  EXPECT_EQ(b.timing.p95_us, 99.25);
}

TEST(CellStore, CrashedOutcomeRoundTrips) {
  const ex::Experiment e = experiment({"a", "b"}, {"s"});
  ex::CellResult r;
  r.cell = {0, 0};
  r.outcome = ex::CellOutcome::crashed;
  r.outcome_detail = "SIGSEGV";
  const auto back = ex::parse_cell_record(e, r.cell, ex::format_cell_record(e, r, "1"), "r");
  EXPECT_EQ(back.result.outcome, ex::CellOutcome::crashed);
  EXPECT_EQ(back.result.outcome_detail, "SIGSEGV");
}

TEST(CellStore, RecordOfAnotherCellOrMalformedIsRefusedNamingFileAndKey) {
  const ex::Experiment e = experiment({"a", "b"}, {"s"});
  const std::string text = ex::format_cell_record(e, sample_result(), "1");
  try {
    ex::parse_cell_record(e, {0, 0}, text, "cells/a__s.toml");
    FAIL() << "a record of pipeline b accepted for a";
  } catch (const rave::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("cells/a__s.toml"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("'pipeline'"), std::string::npos) << error.what();
  }
  std::string cut = text;
  cut.erase(cut.find("scans = "), cut.find('\n', cut.find("scans = ")) - cut.find("scans = ") + 1);
  EXPECT_THROW(ex::parse_cell_record(e, {1, 0}, cut, "r"), rave::InputError);
}

TEST(CellStore, SaveWritesEstimatesThenRecordAndLoadReadsIt) {
  const rave::test::TempFolder folder("cell_store");
  const fs::path dir = folder.dir / "out";
  const ex::Experiment e = experiment({"a", "b"}, {"s"});
  const ex::CellStore store(dir);
  store.create_folders();
  EXPECT_FALSE(store.load(e, {0, 0}).has_value());
  ex::CellResult r;
  r.cell = {0, 0};
  r.estimates_file = ex::estimates_file_of(e, r.cell);
  r.estimates_csv = "stamp,vx\n1,2\n";
  store.save(e, r, "abc");
  EXPECT_TRUE(r.estimates_csv.empty());
  EXPECT_TRUE(fs::exists(dir / "estimates/a__s.csv"));
  const auto back = store.load(e, {0, 0});
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->hash, "abc");
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
  fs::remove_all(dir);
}

TEST(CellStore, ManifestRoundTripsAndAFolderWithoutOneIsRefused) {
  const rave::test::TempFolder folder("manifest");
  const fs::path dir = folder.dir / "out";
  const ex::CellStore store(dir);
  EXPECT_THROW(store.load_manifest(), rave::InputError);
  store.create_folders();
  ex::ShardManifest m;
  m.source.file = "configs/experiments/paper.toml";
  m.source.working_dir = "/work";
  m.source.one_sequence = ex::SequenceSpec{"run", "run.bag", {}};
  m.source.one_sequence->options.fields = "irs";
  m.fingerprint = "0123";
  m.shard = {3, 4};
  m.threads = 2;
  m.complete = true;
  m.sequences = {{0, true}, {2, false}};
  store.save_manifest(m);
  const ex::ShardManifest b = store.load_manifest();
  EXPECT_EQ(b.source.file, m.source.file);
  EXPECT_EQ(b.source.working_dir, m.source.working_dir);
  ASSERT_TRUE(b.source.one_sequence.has_value());
  EXPECT_EQ(b.source.one_sequence->options.fields, "irs");
  EXPECT_EQ(b.shard, (ex::Shard{3, 4}));
  EXPECT_TRUE(b.complete);
  ASSERT_EQ(b.sequences.size(), 2u);
  EXPECT_EQ(b.sequences[1].index, 2u);
  EXPECT_FALSE(b.sequences[1].has_truth);
  fs::remove_all(dir);
}

TEST(Shard, ParsesIOverNAndRefusesTheRest) {
  EXPECT_EQ(ex::parse_shard("2/4", "--shard"), (ex::Shard{2, 4}));
  EXPECT_EQ(ex::parse_shard("1/1", "--shard"), (ex::Shard{1, 1}));
  for (const char* bad : {"0/4", "5/4", "4", "/4", "2/", "a/4", "2/4x", "-1/4", "02/4"}) {
    try {
      ex::parse_shard(bad, "--shard");
      ADD_FAILURE() << bad << " accepted";
    } catch (const rave::InputError& error) {
      EXPECT_NE(std::string(error.what()).find("--shard: expected i/n"), std::string::npos);
    }
  }
}

TEST(Shard, EveryCellInExactlyOneShardOfNearEqualSize) {
  const ex::Experiment e = experiment({"p0", "p1", "p2", "p3", "p4"}, {"s0", "s1", "s2"});
  const auto cells = ex::cells_of(e);
  for (std::size_t n : {1u, 2u, 4u, 7u, 20u}) {
    std::multiset<ex::Cell> seen;
    for (std::size_t i = 1; i <= n; ++i) {
      const auto part = ex::cells_of_shard(e, cells, {i, n});
      EXPECT_LE(part.size(), cells.size() / n + 1);
      EXPECT_GE(part.size(), cells.size() / n);
      seen.insert(part.begin(), part.end());
    }
    EXPECT_EQ(seen, std::multiset<ex::Cell>(cells.begin(), cells.end())) << n;
  }
}

TEST(Shard, AssignmentDependsOnNamesNotOnTheOrderOfTheFile) {
  const ex::Experiment a = experiment({"p0", "p1", "p2"}, {"s0", "s1"});
  const ex::Experiment b = experiment({"p2", "p0", "p1"}, {"s1", "s0"});
  const auto names = [](const ex::Experiment& e, std::size_t i) {
    std::set<std::string> out;
    for (const ex::Cell& c : ex::cells_of_shard(e, ex::cells_of(e), {i, 3})) {
      out.insert(ex::cell_key(e, c));
    }
    return out;
  };
  for (std::size_t i = 1; i <= 3; ++i) EXPECT_EQ(names(a, i), names(b, i)) << i;
  // Contiguous by sequence: 6 cells in 3 shards, sequence s0's three cells in shards 1 and 2.
  EXPECT_EQ(names(a, 1), (std::set<std::string>{"p0__s0", "p1__s0"}));
}
