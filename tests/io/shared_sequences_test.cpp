// The new readers against the recorded sequences they overlap with: RadarScenes sequence 108 and
// nuScenes scene-0061 / 0103, rebuilt in the data sets' own layouts from the shared canonical CSVs
// (or, without ../shared/data, from the committed excerpts), must give the same scans (detections
// to the printed digit), the truth within 1e-4 m/s (vehicle.csv is rounded), and `rave estimate`
// the same estimates file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "dataset_files.hpp"
#include "rave/io/nuscenes.hpp"
#include "rave/io/radarscenes.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/sanitized.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave::test {
namespace {

constexpr int64_t kSequenceStart = 1'543'000'000'000'000;  // us, any integer

struct Recording {
  std::string kind;  // "radarscenes" or "nuscenes"
  fs::path radars_toml;
};

std::vector<Recording> recordings() {
  std::vector<Recording> list = {
      {"radarscenes", fs::path(RAVE_TEST_DATA_DIR) / "radarscenes_108_rig_excerpt" / "radars.toml"},
      {"nuscenes", fs::path(RAVE_TEST_DATA_DIR) / "nuscenes_0061_rig_excerpt" / "radars.toml"}};
  // ../shared/data beside the source tree, or $RAVE_SHARED_DATA (e.g. from a git worktree). Not
  // in the sanitized build (tests/harness/sanitized.hpp): the excerpts above run the same readers
  // and estimator code, and the whole sequences took 24-26 s per test under ASan.
  if (kSanitized) return list;
  const fs::path shared = test::shared_data_dir();
  if (fs::exists(shared / "radarscenes_108" / "radars.toml")) {
    list.push_back({"radarscenes", shared / "radarscenes_108" / "radars.toml"});
    list.push_back({"nuscenes", shared / "nuscenes_0061" / "radars.toml"});
    list.push_back({"nuscenes", shared / "nuscenes_0103" / "radars.toml"});
  }
  return list;
}

// Writes the recording in its data set's layout; returns the spec prefix of its radars.
std::string write_native(const Recording& r, const io::RigRecording& rig, const fs::path& dir,
                         bool exact) {
  if (r.kind == "radarscenes") {
    write_radarscenes(radarscenes_from(rig, kSequenceStart, !exact), dir / "sequence_108");
    return "radarscenes:" + (dir / "sequence_108").string() + ":";
  }
  write_nuscenes(nuscenes_from(rig, kSequenceStart, exact), dir);
  return "nuscenes:" + dir.string() + ":scene-0061:";
}

std::string printed(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", value);
  return buffer;
}

void expect_same_sequence(const io::RadarRecording& csv, io::ScanSource& native,
                          const std::string& what) {
  const std::vector<Scan> scans = io::read_all(native);
  ASSERT_EQ(scans.size(), csv.scans.size()) << what;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const Scan& a = scans[k];
    const Scan& b = csv.scans[k];
    ASSERT_EQ(a.stamp, b.stamp) << what << " scan " << k;
    ASSERT_EQ(a.size(), b.size()) << what << " scan " << k;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(printed(a.x[i]), printed(b.x[i])) << what << " scan " << k << " detection " << i;
      ASSERT_EQ(printed(a.y[i]), printed(b.y[i])) << what << " scan " << k << " detection " << i;
      ASSERT_EQ(printed(a.doppler[i]), printed(b.doppler[i]))
          << what << " scan " << k << " detection " << i;
      ASSERT_EQ(a.z[i], 0.0);
      ASSERT_EQ(a.label[i], b.label[i]) << what << " scan " << k << " detection " << i;
    }
  }
  ASSERT_NE(native.truth(), nullptr);
  ASSERT_EQ(native.truth()->size(), csv.truth.size()) << what;
  double worst = 0.0;
  for (std::size_t k = 0; k < csv.truth.size(); ++k) {
    ASSERT_EQ((*native.truth())[k].stamp, csv.truth[k].stamp) << what;
    worst = std::max(worst,
                     ((*native.truth())[k].velocity - csv.truth[k].velocity).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-4) << what;
}

TEST(SharedSequences, NativeFilesReproduceTheCanonicalCsv) {
  for (const Recording& r : recordings()) {
    const io::RigRecording rig = read_canonical_rig(r.radars_toml).rig;
    for (bool exact : {false, true}) {  // float32 as distributed, and float64
      const fs::path dir = fresh_folder("shared_" + r.kind + (exact ? "_f64" : "_f32"));
      const std::string prefix = write_native(r, rig, dir, exact);
      for (const io::RadarRecording& radar : rig.radars) {
        const auto native = io::open_source(prefix + radar.mounting.name);
        expect_same_sequence(radar, *native, r.radars_toml.string() + " " + radar.mounting.name);
      }
      fs::remove_all(dir);
    }
  }
}

std::string run(const std::string& command) {
  const int status = std::system((command + " 2>/dev/null").c_str());
  return status == 0 ? "" : "failed: " + command;
}

TEST(SharedSequences, EstimateGivesTheSameEstimatesOnNativeFilesAndOnTheCsv) {
  const std::string rave = RAVE_EXECUTABLE;
  const std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  for (const Recording& r : recordings()) {
    const io::RigRecording rig = read_canonical_rig(r.radars_toml).rig;
    const fs::path dir = fresh_folder("estimate_" + r.kind);
    const std::string prefix = write_native(r, rig, dir / "native", true);
    for (const io::RadarRecording& radar : rig.radars) {
      const fs::path& folder = radar.mounting.folder;
      const fs::path csv_out = dir / (radar.mounting.name + "_csv.csv");
      const fs::path native_out = dir / (radar.mounting.name + "_native.csv");
      ASSERT_EQ(run(rave + " estimate --quiet --config " + config + " --scans " + folder.string() +
                    " --out " + csv_out.string()),
                "");
      ASSERT_EQ(run(rave + " estimate --quiet --config " + config + " --scans '" + prefix +
                    radar.mounting.name + "' --out " + native_out.string()),
                "");
      EXPECT_EQ(without_runtime(read_bytes(native_out)), without_runtime(read_bytes(csv_out)))
          << r.radars_toml << " " << radar.mounting.name;
    }
    // rave convert writes the rig back in the canonical layout; its scans read to the same doubles.
    const std::string rig_spec = prefix.substr(0, prefix.size() - 1);
    ASSERT_EQ(
        run(rave + " convert --quiet '" + rig_spec + "' --out " + (dir / "converted").string()),
        "");
    EXPECT_TRUE(fs::exists(dir / "converted" / "vehicle.csv"));
    EXPECT_TRUE(fs::exists(dir / "converted" / "radars.toml"));
    const CanonicalRig converted = read_canonical_rig(dir / "converted" / "radars.toml");
    const io::RigRecording native = io::read_rig(rig_spec);
    ASSERT_EQ(converted.rig.radars.size(), native.radars.size());
    for (std::size_t k = 0; k < native.radars.size(); ++k) {
      const auto& a = converted.rig.radars[k].scans;
      const auto& b = native.radars[k].scans;
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t s = 0; s < a.size(); ++s) {
        EXPECT_EQ(a[s].x, b[s].x);
        EXPECT_EQ(a[s].doppler, b[s].doppler);
        EXPECT_EQ(a[s].label, b[s].label);
      }
    }
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace rave::test
