// rave experiment --shard / --resume and rave experiment merge, end to end through the binary:
// shards + merge give the one-process tables (timing aside); a run killed with SIGKILL and
// resumed recomputes no finished cell; a merge refuses missing cells and foreign shards.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "tests/harness/file_bytes.hpp"
#include "tests/harness/sanitized.hpp"

namespace {

namespace fs = std::filesystem;

using rave::test::read_bytes;
using rave::test::without_runtime;

// `pipelines` copies of the default pipeline (every second one without the filter) on three
// synthetic sequences of `scans` scans.
std::string experiment_text(int pipelines, int scans, int threads) {
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  std::string text = "[experiment]\nthreads = " + std::to_string(threads) + "\n";
  for (int p = 0; p < pipelines; ++p) {
    text += "[[pipeline]]\nname = \"p" + std::to_string(p) + "\"\nconfig = \"" + config + "\"\n" +
            (p % 2 ? "filter = false\n" : "");
  }
  const std::string n = std::to_string(scans);
  text += "[[sequence]]\nname = \"urban\"\npath = \"synthetic:vehicle_urban_3d:scans=" + n + "\"\n";
  text += "[[sequence]]\nname = \"car\"\npath = \"synthetic:automotive_2d:scans=" + n + "\"\n";
  text += "[[sequence]]\nname = \"crowd\"\npath = \"synthetic:crowd_mover_3d:scans=" + n + "\"\n";
  return text;
}

int run_rave(const std::string& arguments, const fs::path& log) {
  const std::string command =
      std::string(RAVE_EXECUTABLE) + " " + arguments + " 2> " + log.string();
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// results.csv without the timing columns.
std::string csv_without_timing(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    if (keep.empty()) {
      for (const auto& name : fields) {
        keep.push_back(name != "median_us" && name != "p95_us" && name != "mean_us" &&
                       name != "wall_s");
      }
    }
    for (std::size_t i = 0; i < fields.size(); ++i) out += keep.at(i) ? fields[i] + "," : "";
    out += "\n";
  }
  return out;
}

// results.md without the timing line and the per-run median / p95 columns.
std::string markdown_without_timing(const std::string& md) {
  std::istringstream in(md);
  std::string out, line;
  bool per_run = false;
  while (std::getline(in, line)) {
    if (line.find(" runs on ") != std::string::npos) continue;
    per_run = per_run || line == "## Per run";
    if (per_run && line.rfind("| ", 0) == 0) {
      std::vector<std::string> fields;
      std::stringstream row(line);
      for (std::string f; std::getline(row, f, '|');) fields.push_back(f);
      if (fields.size() > 7) fields.erase(fields.begin() + 6, fields.begin() + 8);
      line.clear();
      for (const auto& f : fields) line += f + "|";
    }
    out += line + "\n";
  }
  return out;
}

std::string json_without_timing(const std::string& json) {
  static const std::regex timing("\"(wall_s|median_us|p95_us|mean_us|threads)\": [^,}\\n]*");
  return std::regex_replace(json, timing, "\"$1\": -");
}

void expect_same_tables(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(csv_without_timing(read_bytes(a / "results.csv")),
            csv_without_timing(read_bytes(b / "results.csv")));
  EXPECT_EQ(markdown_without_timing(read_bytes(a / "results.md")),
            markdown_without_timing(read_bytes(b / "results.md")));
  EXPECT_EQ(json_without_timing(read_bytes(a / "results.json")),
            json_without_timing(read_bytes(b / "results.json")));
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(a / "estimates")) {
    ++files;
    const fs::path other = b / "estimates" / entry.path().filename();
    EXPECT_EQ(without_runtime(read_bytes(entry.path())), without_runtime(read_bytes(other)))
        << other;
  }
  EXPECT_GT(files, 0u);
  for (const auto& entry : fs::directory_iterator(a / "truth")) {
    EXPECT_EQ(read_bytes(entry.path()), read_bytes(b / "truth" / entry.path().filename()));
  }
}

struct RecordStamp {
  ino_t inode;
  long long mtime_ns;
  friend bool operator==(const RecordStamp&, const RecordStamp&) = default;
};

std::map<std::string, RecordStamp> records(const fs::path& dir) {
  std::map<std::string, RecordStamp> out;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(dir / "cells", error)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".toml" || name.find(".tmp") != std::string::npos) continue;
    struct stat st {};
    if (stat(entry.path().c_str(), &st) != 0) continue;
    out[name] = {st.st_ino, st.st_mtim.tv_sec * 1'000'000'000LL + st.st_mtim.tv_nsec};
  }
  return out;
}

}  // namespace

TEST(ExperimentShards, ThreeShardsMergedEqualOneProcess) {
  const rave::test::TempFolder f("shards_merge");
  std::ofstream(f.dir / "exp.toml") << experiment_text(4, 30, 2);
  const std::string file = (f.dir / "exp.toml").string();
  ASSERT_EQ(run_rave("experiment " + file + " --out " + (f.dir / "one").string(), f.dir / "log"), 0)
      << read_bytes(f.dir / "log");
  std::string shards;
  for (int i = 1; i <= 3; ++i) {
    const std::string dir = (f.dir / ("shard-" + std::to_string(i))).string();
    ASSERT_EQ(run_rave("experiment " + file + " --shard " + std::to_string(i) + "/3 --out " + dir,
                       f.dir / "log"),
              0)
        << read_bytes(f.dir / "log");
    shards += " " + dir;
  }
  // Given out of order: the merge follows the experiment, not the arguments.
  const std::string reversed = (f.dir / "shard-3").string() + " " + (f.dir / "shard-1").string() +
                               " " + (f.dir / "shard-2").string();
  ASSERT_EQ(run_rave("experiment merge " + reversed + " --out " + (f.dir / "merged").string(),
                     f.dir / "log"),
            0)
      << read_bytes(f.dir / "log");
  expect_same_tables(f.dir / "one", f.dir / "merged");
  // Each shard ran 4 of the 12 cells.
  EXPECT_EQ(records(f.dir / "shard-2").size(), 4u);
}

TEST(ExperimentShards, MergeNamesMissingCellsAndRefusesForeignShards) {
  const rave::test::TempFolder f("shards_refuse");
  std::ofstream(f.dir / "exp.toml") << experiment_text(2, 10, 1);
  std::ofstream(f.dir / "other.toml") << experiment_text(3, 10, 1);
  const std::string file = (f.dir / "exp.toml").string();
  for (int i = 1; i <= 2; ++i) {
    ASSERT_EQ(run_rave("experiment " + file + " --shard " + std::to_string(i) + "/2 --out " +
                           (f.dir / ("s" + std::to_string(i))).string(),
                       f.dir / "log"),
              0);
  }
  ASSERT_EQ(run_rave("experiment " + (f.dir / "other.toml").string() + " --shard 2/2 --out " +
                         (f.dir / "o2").string(),
                     f.dir / "log"),
            0);
  const std::string out = " --out " + (f.dir / "merged").string();
  EXPECT_EQ(run_rave("experiment merge " + (f.dir / "s1").string() + out, f.dir / "log"), 1);
  const std::string missing = read_bytes(f.dir / "log");
  EXPECT_NE(missing.find("3 of 6 cells are missing"), std::string::npos) << missing;
  EXPECT_NE(missing.find("p0 x urban: its shard 2/2 was not given"), std::string::npos) << missing;
  EXPECT_EQ(
      run_rave("experiment merge " + (f.dir / "s1").string() + " " + (f.dir / "o2").string() + out,
               f.dir / "log"),
      1);
  EXPECT_NE(read_bytes(f.dir / "log").find("are shards of different experiments"),
            std::string::npos)
      << read_bytes(f.dir / "log");
  fs::remove(f.dir / "s2/cells/p1__urban.toml");
  EXPECT_EQ(
      run_rave("experiment merge " + (f.dir / "s1").string() + " " + (f.dir / "s2").string() + out,
               f.dir / "log"),
      1);
  EXPECT_NE(read_bytes(f.dir / "log").find("p1 x urban: no record in"), std::string::npos)
      << read_bytes(f.dir / "log");
  EXPECT_FALSE(fs::exists(f.dir / "merged/results.csv"));
  EXPECT_EQ(run_rave("experiment " + file + " --shard 3/2 --out x", f.dir / "log"), 2);
}

TEST(ExperimentShards, RunKilledHalfwayResumesWithoutRecomputingAFinishedCell) {
  const rave::test::TempFolder f("shards_kill");
  // 12 cells of 1000 scans on one thread: about 50 ms a cell in the release build, long enough to
  // be caught halfway by a poll every 2 ms; under the sanitizers 100 scans take 0.3 s a cell.
  std::ofstream(f.dir / "exp.toml") << experiment_text(4, rave::test::kSanitized ? 100 : 1000, 1);
  const fs::path out = f.dir / "out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string file = (f.dir / "exp.toml").string();
    std::freopen("/dev/null", "w", stderr);
    execl(RAVE_EXECUTABLE, RAVE_EXECUTABLE, "experiment", file.c_str(), "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (records(out).size() < 6 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  const auto finished = records(out);
  ASSERT_GE(finished.size(), 6u);
  ASSERT_LT(finished.size(), 12u);
  EXPECT_FALSE(fs::exists(out / "results.csv"));

  ASSERT_EQ(
      run_rave("experiment " + (f.dir / "exp.toml").string() + " --resume --out " + out.string(),
               f.dir / "log"),
      0)
      << read_bytes(f.dir / "log");
  const auto after = records(out);
  EXPECT_EQ(after.size(), 12u);
  std::size_t rewritten = 0;
  for (const auto& [name, stamp] : after) {
    const auto before = finished.find(name);
    if (before == finished.end()) {
      ++rewritten;
    } else {
      EXPECT_EQ(stamp, before->second) << name << " was recomputed";
    }
  }
  EXPECT_EQ(rewritten, 12u - finished.size());
  const std::string log = read_bytes(f.dir / "log");
  EXPECT_NE(log.find(std::to_string(finished.size()) + " of 12 cells reused"), std::string::npos)
      << log;
  EXPECT_NE(log.find("12 cells: 12 ok (" + std::to_string(finished.size()) + " reused)"),
            std::string::npos)
      << log;
}
