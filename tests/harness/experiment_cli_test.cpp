// rave experiment end to end on small synthetic sequences.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/harness/file_bytes.hpp"

namespace {

namespace fs = std::filesystem;

using rave::test::read_bytes;
using rave::test::without_runtime;

fs::path setup(const std::string& name, const std::string& experiment) {
  const fs::path dir = rave::test::fresh_folder("experiment_" + name);
  std::ofstream(dir / "exp.toml") << experiment;
  return dir;
}

const std::string kExperiment = std::string(R"(
[experiment]
threads = 2

[[pipeline]]
name = "ransac_ls"
config = ")") + RAVE_SOURCE_DIR +
                                R"(/configs/default.toml"

[[pipeline]]
name = "ransac_ls_nofilter"
label = "RANSAC + LS, no filter"
config = ")" + RAVE_SOURCE_DIR + R"(/configs/default.toml"
filter = false

[[sequence]]
name = "urban"
path = "synthetic:vehicle_urban_3d:scans=30"

[[sequence]]
name = "car2d"
path = "synthetic:automotive_2d:scans=20,seed=4"

[[table]]
name = "filter"
title = "Filter on / off"
)";

TEST(ExperimentCli, WritesResultsTablesAndEstimatesPerRun) {
  const fs::path dir = setup("ok", kExperiment);
  const std::string command = std::string(RAVE_EXECUTABLE) + " experiment " +
                              (dir / "exp.toml").string() + " --out " + (dir / "out").string() +
                              " 2> " + (dir / "stderr.txt").string();
  ASSERT_EQ(std::system(command.c_str()), 0) << read_bytes(dir / "stderr.txt");
  const std::string csv = read_bytes(dir / "out/results.csv");
  std::size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(lines, 1u + 4u);  // header + 2 pipelines x 2 sequences
  EXPECT_NE(csv.find("ransac_ls,urban,30,"), std::string::npos);
  const std::string md = read_bytes(dir / "out/results.md");
  EXPECT_NE(md.find("## Filter on / off"), std::string::npos);
  EXPECT_NE(md.find("| pipeline | urban | car2d |"), std::string::npos);
  EXPECT_NE(md.find("**"), std::string::npos);
  EXPECT_NE(md.find("| RANSAC + LS, no filter |"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out/estimates/ransac_ls__urban.csv"));
  EXPECT_TRUE(fs::exists(dir / "out/truth/car2d.csv"));
  const std::string json = read_bytes(dir / "out/results.json");
  EXPECT_NE(json.find("\"inlier_precision\": 0."), std::string::npos);  // synthetic labels
  EXPECT_NE(read_bytes(dir / "stderr.txt").find("[4/4]"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ExperimentCli, ThreadCountDoesNotChangeResults) {
  const fs::path dir = setup("threads", kExperiment);
  for (const char* threads : {"1", "2"}) {
    const std::string command = std::string(RAVE_EXECUTABLE) + " experiment " +
                                (dir / "exp.toml").string() + " --threads " + threads + " --out " +
                                (dir / threads).string() + " 2> /dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  EXPECT_EQ(read_bytes(dir / "1/estimates/ransac_ls__urban.csv").substr(0, 200).size(), 200u);
  // Runtimes differ between runs; velocities and statuses must not.
  EXPECT_EQ(without_runtime(read_bytes(dir / "1/estimates/ransac_ls_nofilter__car2d.csv")),
            without_runtime(read_bytes(dir / "2/estimates/ransac_ls_nofilter__car2d.csv")));
  fs::remove_all(dir);
}

TEST(ExperimentCli, BadExperimentFileNamesLineAndKey) {
  const fs::path dir =
      setup("bad", "[[pipeline]]\nname = \"a\"\nconfig = \"x.toml\"\ncolour = 3\n");
  const std::string command = std::string(RAVE_EXECUTABLE) + " experiment " +
                              (dir / "exp.toml").string() + " --out " + (dir / "out").string() +
                              " 2> " + (dir / "stderr.txt").string();
  EXPECT_EQ(WEXITSTATUS(std::system(command.c_str())), 1);
  const std::string message = read_bytes(dir / "stderr.txt");
  EXPECT_NE(message.find("exp.toml:4: [[pipeline]] 1: unknown key 'colour'"), std::string::npos)
      << message;
  fs::remove_all(dir);
}

}  // namespace
