// execute(): crash isolation with deliberately broken plugins, resume by input hash, and that
// isolated cells compute what in-process cells compute.
#include "rave/experiment/execute.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "rave/experiment/reports.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"

namespace ex = rave::experiment;
namespace fs = std::filesystem;

namespace {

using rave::test::read_bytes;
using rave::test::without_runtime;

// A pipeline config solving with `solver`, loading the broken plugins' folder.
void write_pipeline(const fs::path& file, const std::string& solver) {
  std::ofstream(file) << "[pipeline]\nplugin_path = [\"" << RAVE_BROKEN_PLUGIN_DIR
                      << "\"]\n[rejector]\nplugin = \"ransac\"\n[solver]\nplugin = \"" << solver
                      << "\"\n";
}

ex::Experiment broken_experiment(const fs::path& dir, const std::string& settings) {
  write_pipeline(dir / "segfaults.toml", "broken_segfaults");
  write_pipeline(dir / "aborts.toml", "broken_aborts");
  write_pipeline(dir / "loops.toml", "broken_loops");
  const std::string good = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  std::ofstream(dir / "exp.toml")
      << "[experiment]\n"
      << settings << "\n"
      << "[[pipeline]]\nname = \"good\"\nconfig = \"" << good << "\"\n"
      << "[[pipeline]]\nname = \"segfaults\"\nconfig = \"segfaults.toml\"\n"
      << "[[pipeline]]\nname = \"aborts\"\nconfig = \"aborts.toml\"\n"
      << "[[pipeline]]\nname = \"loops\"\nconfig = \"loops.toml\"\n"
      << "[[sequence]]\nname = \"car\"\npath = \"synthetic:automotive_2d:scans=20\"\n";
  return ex::load_experiment(dir / "exp.toml", ex::Sequences::required);
}

// execute() with the experiment's own plugins, as rave experiment loads them.
ex::ExecuteResult execute(const ex::Experiment& experiment, const ex::ExecuteOptions& options) {
  rave::PluginRegistry registry;
  ex::load_plugins(experiment, registry);
  return ex::execute(experiment, registry, options);
}

ex::ExecuteOptions options_for(const fs::path& out) {
  ex::ExecuteOptions o;
  o.out_dir = out;
  o.threads = 2;
  o.log = stderr;
  return o;
}

ex::Experiment good_experiment(bool isolate) {
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  return ex::parse_experiment(
      std::string("[experiment]\nisolate = ") + (isolate ? "true" : "false") +
          "\n[[pipeline]]\nname = \"a\"\nconfig = \"" + config +
          "\"\n[[pipeline]]\nname = \"b\"\nconfig = \"" + config +
          "\"\nfilter = false\n"
          "[[sequence]]\nname = \"urban\"\npath = \"synthetic:vehicle_urban_3d:scans=25\"\n"
          "[[sequence]]\nname = \"car\"\npath = \"synthetic:automotive_2d:scans=15,seed=3\"\n",
      "/x/exp.toml", ex::Sequences::required);
}

}  // namespace

TEST(Execute, BrokenPluginsCrashOrTimeOutTheirCellsAndTheOthersGoOn) {
  const rave::test::TempFolder folder("execute_broken");
  const ex::Experiment e = broken_experiment(folder.dir, "cell_timeout_s = 1");
  EXPECT_TRUE(e.isolate);  // a limit implies isolation
  const ex::ExecuteResult r = execute(e, options_for(folder.dir / "out"));
  ASSERT_EQ(r.cells.size(), 4u);
  EXPECT_EQ(r.cells[0].outcome, ex::CellOutcome::ok);
  EXPECT_EQ(r.cells[0].scans, 20u);
  EXPECT_GT(r.cells[0].score.ok, 0u);
  EXPECT_EQ(r.cells[1].outcome, ex::CellOutcome::crashed);
  EXPECT_EQ(r.cells[1].outcome_detail, "SIGSEGV");
  EXPECT_EQ(r.cells[2].outcome, ex::CellOutcome::crashed);
  EXPECT_EQ(r.cells[2].outcome_detail, "SIGABRT");
  EXPECT_EQ(r.cells[3].outcome, ex::CellOutcome::timeout);
  EXPECT_EQ(r.cells[3].outcome_detail, "1 s");

  ex::write_reports(folder.dir / "out", {e, r.cells, r.sequence_has_truth, 1.0, 2});
  const std::string md = read_bytes(folder.dir / "out/results.md");
  EXPECT_NE(md.find("| segfaults | crashed (SIGSEGV) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| loops | timeout (1 s) |"), std::string::npos) << md;
  const std::string json = read_bytes(folder.dir / "out/results.json");
  EXPECT_NE(json.find("\"outcome\": \"crashed\", \"outcome_detail\": \"SIGABRT\""),
            std::string::npos);
  // The crash is recorded, so a merge sees it too.
  const auto stored = ex::CellStore(folder.dir / "out").load(e, {1, 0});
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->result.outcome, ex::CellOutcome::crashed);
}

TEST(Execute, PluginsFromOutsideTheBuildAreIsolatedWithoutBeingAsked) {
  const rave::test::TempFolder folder("execute_outside");
  const ex::Experiment e = broken_experiment(folder.dir, "");
  EXPECT_FALSE(e.isolate);
  rave::PluginRegistry registry;
  ex::load_plugins(e, registry);
  EXPECT_FALSE(ex::needs_isolation(e, e.pipelines[0], registry));
  EXPECT_TRUE(ex::needs_isolation(e, e.pipelines[1], registry));
  ex::Experiment without_loop = e;
  without_loop.tables[0].pipelines = {0, 1, 2};  // no time limit: leave out the endless one
  const ex::ExecuteResult r = execute(without_loop, options_for(folder.dir / "out"));
  ASSERT_EQ(r.cells.size(), 3u);
  EXPECT_EQ(r.cells[0].outcome, ex::CellOutcome::ok);
  EXPECT_EQ(r.cells[1].outcome_detail, "SIGSEGV");
  EXPECT_EQ(r.cells[2].outcome_detail, "SIGABRT");
}

TEST(Execute, IsolatedCellsComputeWhatInProcessCellsCompute) {
  const rave::test::TempFolder folder("execute_same");
  const auto here = execute(good_experiment(false), options_for(folder.dir / "here"));
  const auto child = execute(good_experiment(true), options_for(folder.dir / "child"));
  ASSERT_EQ(here.cells.size(), 4u);
  ASSERT_EQ(child.cells.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(child.cells[i].outcome, ex::CellOutcome::ok);
    EXPECT_EQ(child.cells[i].score.errors.rmse.head<2>(),
              here.cells[i].score.errors.rmse.head<2>());
    const std::string file = here.cells[i].estimates_file;
    EXPECT_EQ(without_runtime(read_bytes(folder.dir / "child" / file)),
              without_runtime(read_bytes(folder.dir / "here" / file)));
  }
}

TEST(Execute, ResumeReusesFinishedCellsAndRerunsChangedOnes) {
  const rave::test::TempFolder folder("execute_resume");
  ex::ExecuteOptions o = options_for(folder.dir / "out");
  const ex::Experiment e = good_experiment(false);
  const auto first = execute(e, o);
  EXPECT_EQ(first.computed, 4u);
  o.resume = true;
  const auto again = execute(e, o);
  EXPECT_EQ(again.reused, 4u);
  EXPECT_EQ(again.computed, 0u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(again.cells[i].score.errors.rmse.head<2>(),
              first.cells[i].score.errors.rmse.head<2>());
    EXPECT_EQ(again.cells[i].wall_seconds, first.cells[i].wall_seconds);  // from the record
  }
  // Another seed for pipeline b: its two cells' hashes change, a's do not.
  ex::Experiment changed = e;
  changed.pipelines[1].config.pipeline.seed = 99;
  const auto rerun = execute(changed, o);
  EXPECT_EQ(rerun.reused, 2u);
  EXPECT_EQ(rerun.computed, 2u);
  // A record that is gone is recomputed; without --resume everything is.
  fs::remove(folder.dir / "out/cells/a__car.toml");
  EXPECT_EQ(execute(changed, o).computed, 1u);
  o.resume = false;
  EXPECT_EQ(execute(changed, o).computed, 4u);
}

// A sequence that cannot be read stops the run with the sequence's name, not only its path.
TEST(Execute, AnUnreadableSequenceIsNamed) {
  const rave::test::TempFolder folder("execute_unreadable");
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  const ex::Experiment experiment =
      ex::parse_experiment("[[pipeline]]\nname = \"a\"\nconfig = \"" + config +
                               "\"\n[[sequence]]\nname = \"lab run\"\npath = \"nosuch_folder\"\n",
                           (folder.dir / "exp.toml").string(), ex::Sequences::required);
  const std::string message = rave::test::input_error_of(
      [&] { execute(experiment, options_for(folder.dir / "out")); }, "no error");
  EXPECT_NE(message.find("sequence 'lab run': " + (folder.dir / "nosuch_folder").string() +
                         ": no such file"),
            std::string::npos)
      << message;
}
