#include "rave/io/radarscenes.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "dataset_files.hpp"
#include "rave/error.hpp"
#include "tests/harness/input_error.hpp"

namespace rave::test {
namespace {

constexpr int64_t kFirstTimestamp = 1'500'000'000'000;  // first_timestamp [us]

// Two radars on a car at 10 m/s turning at 0.2 rad/s; odometry at 50 Hz; radar 1 sees three
// detections per scan (one on a moving car), radar 2's second scan is empty.
RadarScenesFiles small_sequence(bool float32) {
  RadarScenesFiles f;
  f.first_timestamp = kFirstTimestamp;
  f.float32 = float32;
  f.sensors = {{1, 3.663, -0.873, -1.484}, {2, 3.86, -0.70, -0.436}};
  for (int k = 0; k < 30; ++k) {
    f.odometry.push_back({kFirstTimestamp + 20'000 * k, 1.0 * k, 2.0, 0.1, 10.0 + 0.1 * k, 0.2});
  }
  for (int k = 0; k < 4; ++k) {
    const int64_t t = kFirstTimestamp + 75'000 * k + 5'000;
    add_scene(f, t, 1,
              {{0, 1, 10.0 + k, 0.1, 5.0, -9.0, 11},
               {0, 1, 20.0, -0.3, 3.0, -8.5, 11},
               {0, 1, 15.0, 0.5, 10.0, 2.0, 0}});
    add_scene(f, t + 30'000, 2,
              k == 1 ? std::vector<RsDetection>{}
                     : std::vector<RsDetection>{{0, 2, 8.0, 0.2, 1.0, -7.0, 11}});
  }
  return f;
}

TEST(RadarScenes, ScansAreInTheSensorFrameWithDopplerLabelsAndTruthFromTheOdometry) {
  const fs::path dir = fresh_folder("rs_basic") / "sequence_1";
  write_radarscenes(small_sequence(false), dir);
  const auto source = io::open_source("radarscenes:" + dir.string() + ":radar1");
  const std::vector<Scan> scans = io::read_all(*source);
  ASSERT_EQ(scans.size(), 4u);
  EXPECT_DOUBLE_EQ(scans[1].stamp, 0.080);  // (75000 + 5000) us after first_timestamp
  ASSERT_EQ(scans[1].size(), 3u);
  EXPECT_NEAR(scans[1].x[0], 11.0 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(scans[1].y[0], 11.0 * std::sin(0.1), 1e-12);
  EXPECT_EQ(scans[1].z[0], 0.0);
  EXPECT_EQ(scans[1].doppler[2], 2.0);
  EXPECT_EQ(scans[1].label, (std::vector<int8_t>{1, 1, 0}));
  ASSERT_NE(source->truth(), nullptr);
  ASSERT_EQ(source->truth()->size(), 4u);
  // Scan 1 at 80 ms: the nearest odometry row is k = 4 (80 ms): v = 10.4, w = 0.2.
  const Eigen::Vector3d expected =
      radar_velocity_on_vehicle(make_mount("radar1", {3.663, -0.873, 0.0}, -1.484), 10.4, 0.2);
  EXPECT_NEAR(((*source->truth())[1].velocity - expected).norm(), 0.0, 1e-12);
  // v_radar = R(-yaw)(v - w y, w x): radar 1 looks right, so it moves mostly along its +y.
  EXPECT_NEAR(expected.y(), std::sin(1.484) * (10.4 + 0.2 * 0.873) + std::cos(1.484) * 0.2 * 3.663,
              1e-12);
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, AnEmptySceneHasTruthButNoScan) {
  const fs::path dir = fresh_folder("rs_empty") / "sequence_1";
  write_radarscenes(small_sequence(true), dir);
  const auto source = io::open_source("radarscenes:" + dir.string() + ":radar2");
  EXPECT_EQ(io::read_all(*source).size(), 3u);
  ASSERT_NE(source->truth(), nullptr);
  EXPECT_EQ(source->truth()->size(), 4u);
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, Float32MembersAsDistributedReadToTheirPrecision) {
  const fs::path dir = fresh_folder("rs_f32") / "sequence_1";
  write_radarscenes(small_sequence(true), dir);
  const io::RigRecording rig = io::read_radarscenes_sequence(dir);
  ASSERT_EQ(rig.radars.size(), 2u);
  EXPECT_EQ(rig.radars[0].mounting.name, "radar1");
  EXPECT_NEAR(rig.radars[0].mounting.yaw, -1.484, 1e-12);  // sensors.json is text: exact
  EXPECT_NEAR(rig.radars[0].scans[0].x[1], 20.0 * std::cos(-0.3), 1e-5);
  ASSERT_EQ(rig.vehicle.size(), 30u);
  EXPECT_NEAR(rig.vehicle[3].v, 10.3, 1e-6);
  EXPECT_DOUBLE_EQ(rig.vehicle[3].stamp, 0.06);
  EXPECT_EQ(rig.name, "sequence_1");
  fs::remove_all(dir.parent_path());
}

// The message of reading `dir` as radar1 (empty when it reads).
std::string radarscenes_error(const fs::path& dir) {
  return rave::test::input_error_of(
      [&] { io::read_all(*io::open_source("radarscenes:" + dir.string() + ":radar1")); });
}

TEST(RadarScenes, AMissingTableNamesTheFileAndTheTable) {
  const fs::path dir = fresh_folder("rs_no_odometry") / "sequence_1";
  RadarScenesFiles f = small_sequence(true);
  f.omit_table = "odometry";
  write_radarscenes(f, dir);
  const std::string message = radarscenes_error(dir);
  EXPECT_NE(message.find("radar_data.h5: table 'odometry': expected this dataset, found none"),
            std::string::npos)
      << message;
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, AMemberOfTheWrongTypeNamesTheMember) {
  const fs::path dir = fresh_folder("rs_string_vr") / "sequence_1";
  RadarScenesFiles f = small_sequence(true);
  f.string_member = "vr";
  write_radarscenes(f, dir);
  const std::string message = radarscenes_error(dir);
  EXPECT_NE(
      message.find("table 'radar_data': member 'vr': expected an integer or float, found a string"),
      std::string::npos)
      << message;
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, SceneRowsOutsideTheTableAreRefusedNamingTheKey) {
  const fs::path dir = fresh_folder("rs_rows") / "sequence_1";
  RadarScenesFiles f = small_sequence(true);
  f.scenes.back().end = 1000;
  write_radarscenes(f, dir);
  const std::string message = radarscenes_error(dir);
  EXPECT_NE(message.find("key 'radar_indices': expected rows within the"), std::string::npos)
      << message;
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, SceneRowsOfAnotherSensorAreRefused) {
  const fs::path dir = fresh_folder("rs_sensor") / "sequence_1";
  RadarScenesFiles f = small_sequence(true);
  f.scenes[0].sensor = 2;  // rows of radar 1 claimed by radar 2
  write_radarscenes(f, dir);
  try {
    io::read_radarscenes_sequence(dir);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("table 'radar_data': row 0: expected a detection of the scene"),
        std::string::npos)
        << e.what();
  }
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, DamagedJsonAndHdf5FilesGetClearErrors) {
  const fs::path dir = fresh_folder("rs_damaged") / "sequence_1";
  write_radarscenes(small_sequence(true), dir);
  write_file(dir / "scenes.json", "{\"first_timestamp\": \"soon\", \"scenes\": {}}");
  EXPECT_NE(radarscenes_error(dir).find(
                "scenes.json: key 'first_timestamp': expected an integer, found the string"),
            std::string::npos)
      << radarscenes_error(dir);
  write_file(dir / "scenes.json", "{\"first_timestamp\": 1, \"scenes\": {");
  EXPECT_NE(radarscenes_error(dir).find("scenes.json: expected JSON, found a parse error"),
            std::string::npos);
  write_radarscenes(small_sequence(true), dir);
  write_file(dir / "radar_data.h5", "not an HDF5 file at all");
  EXPECT_NE(radarscenes_error(dir).find("radar_data.h5: expected an HDF5 file"), std::string::npos)
      << radarscenes_error(dir);
  fs::remove(dir.parent_path() / "sensors.json");
  EXPECT_NE(radarscenes_error(dir).find("expected sensors.json"), std::string::npos)
      << radarscenes_error(dir);
  fs::remove_all(dir.parent_path());
}

TEST(RadarScenes, SpecsNameOneRadarOrTheRig) {
  EXPECT_EQ(io::parse_radarscenes_spec("radarscenes:/d/sequence_1:radar3").radar, "radar3");
  EXPECT_EQ(io::parse_radarscenes_spec("radarscenes:/d/sequence_1").radar, "");
  EXPECT_EQ(io::parse_radarscenes_spec("radarscenes:/d/sequence_1").sequence, "/d/sequence_1");
  EXPECT_TRUE(io::is_rig_spec("radarscenes:/d/sequence_1"));
  EXPECT_FALSE(io::is_rig_spec("radarscenes:/d/sequence_1:radar1"));
  EXPECT_THROW(io::open_source("radarscenes:/d/sequence_1"),
               InputError);  // a rig is no scan source
  const fs::path dir = fresh_folder("rs_radar") / "sequence_1";
  write_radarscenes(small_sequence(true), dir);
  try {
    io::open_source("radarscenes:" + dir.string() + ":radar7");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("expected one of the radars radar1, radar2, found 'radar7'"),
        std::string::npos)
        << e.what();
  }
  fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace rave::test
