#include "rave/io/nuscenes.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "dataset_files.hpp"
#include "rave/error.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"

namespace rave::test {
namespace {

constexpr int64_t kFirstSample = 1'532'402'927'647'951;  // the first sample [us]
constexpr double kSpeed = 8.0, kYawRate = 0.15;

// The car drives a circle at kSpeed, kYawRate; its pose at t seconds after the first sample.
void pose_at(double t, double& x, double& y, double& yaw) {
  yaw = 0.3 + kYawRate * t;
  const double radius = kSpeed / kYawRate;
  x = 100.0 + radius * (std::sin(yaw) - std::sin(0.3));
  y = 50.0 - radius * (std::cos(yaw) - std::cos(0.3));
}

const RadarMount kFront = make_mount("front", {3.412, 0.0, 0.5}, 0.0035);
const RadarMount kLeft = make_mount("left", {2.422, 0.8, 0.78}, 1.542);

// Static points seen by a radar of the car: vx, vy = the range rate split on the radar's axes,
// range rate = -(p/|p|) . v_radar (true motion, not the reader's).
std::vector<NsPoint> static_points(const RadarMount& m, int count) {
  const Eigen::Vector3d v = radar_velocity_on_vehicle(m, kSpeed, kYawRate);
  std::vector<NsPoint> points;
  for (int i = 0; i < count; ++i) {
    const double az = -0.6 + 1.2 * i / std::max(1, count - 1), r = 10.0 + 3.0 * i;
    const double x = r * std::cos(az), y = r * std::sin(az);
    const double rate = -(x * v.x() + y * v.y()) / r;
    points.push_back({x, y, rate * x / r, rate * y / r, 5.0, i == 0 ? 0 : 1});
  }
  return points;
}

NuScenesFiles small_scene() {
  NuScenesFiles f;
  f.first_sample_timestamp = kFirstSample;
  f.mountings = {{"RADAR_FRONT", kFront}, {"RADAR_FRONT_LEFT", kLeft}};
  for (int k = 0; k < 12; ++k) {
    for (const auto& [channel, m] : f.mountings) {
      NsSweep s;
      s.channel = channel;
      s.timestamp = kFirstSample + 75'000 * k + (channel == "RADAR_FRONT" ? 10'000 : 40'000);
      pose_at(static_cast<double>(s.timestamp - kFirstSample) / 1e6, s.ego_x, s.ego_y, s.ego_yaw);
      s.points =
          (k == 5 && channel == "RADAR_FRONT_LEFT") ? std::vector<NsPoint>{} : static_points(m, 6);
      f.sweeps.push_back(s);
    }
  }
  return f;
}

TEST(NuScenes, DopplerFromVxVyAgreesWithTheEgoPoseVelocity) {
  const fs::path root = fresh_folder("ns_basic");
  write_nuscenes(small_scene(), root);
  const auto source = io::open_source("nuscenes:" + root.string() + ":scene-0001:RADAR_FRONT");
  const std::vector<Scan> scans = io::read_all(*source);
  ASSERT_EQ(scans.size(), 12u);
  ASSERT_NE(source->truth(), nullptr);
  ASSERT_EQ(source->truth()->size(), 12u);
  EXPECT_DOUBLE_EQ(scans[2].stamp, 0.160);
  // Without the CAN bus the truth is the ego poses' central differences: on a circle sampled
  // every ~37 ms the chord error is v (w dt)^2 / 24 < 1e-5 m/s; float32 PCDs add ~1e-6.
  const Eigen::Vector3d expected = radar_velocity_on_vehicle(kFront, kSpeed, kYawRate);
  for (std::size_t k = 1; k + 1 < scans.size(); ++k) {
    const Eigen::Vector3d truth = (*source->truth())[k].velocity;
    EXPECT_NEAR((truth - expected).norm(), 0.0, 1e-4) << k;
    for (std::size_t i = 0; i < scans[k].size(); ++i) {
      const Eigen::Vector3d p(scans[k].x[i], scans[k].y[i], 0.0);
      EXPECT_NEAR(scans[k].doppler[i], -p.normalized().dot(truth), 1e-4) << k << " " << i;
    }
  }
  EXPECT_EQ(scans[0].label[0], 0);  // dyn_prop 0: moving
  EXPECT_EQ(scans[0].label[1], 1);  // dyn_prop 1: stationary
  fs::remove_all(root);
}

TEST(NuScenes, TheSceneIsARigWithTheCanBusWhenPresent) {
  const fs::path root = fresh_folder("ns_rig");
  NuScenesFiles f = small_scene();
  for (int k = 0; k < 60; ++k) {
    const double t = 0.02 * k;
    NsCanPose p{kFirstSample + 20'000 * k, 0.0, 0.0, 0.0, 5.0 + t, -0.1};
    pose_at(t, p.x, p.y, p.yaw);
    f.can_pose.push_back(p);
    f.imu.push_back({kFirstSample + 20'000 * k, -0.1, 0.5, 0.01});
  }
  write_nuscenes(f, root);
  const io::RigRecording rig = io::read_rig("nuscenes:" + root.string() + ":scene-0001");
  ASSERT_EQ(rig.radars.size(), 2u);
  EXPECT_EQ(rig.radars[0].mounting.name, "front");
  EXPECT_EQ(rig.radars[1].mounting.name, "left");
  EXPECT_NEAR(rig.radars[1].mounting.yaw, 1.542, 1e-12);
  EXPECT_NEAR(rig.radars[1].mounting.translation.z(), 0.78, 1e-12);
  EXPECT_EQ(rig.radars[1].scans.size(), 11u);  // one empty sweep: truth only
  EXPECT_EQ(rig.radars[1].truth.size(), 12u);
  ASSERT_EQ(rig.vehicle.size(), 60u);
  EXPECT_NEAR(rig.vehicle[10].v, 5.2, 1e-12);
  ASSERT_EQ(rig.imu.size(), 60u);
  EXPECT_EQ(rig.imu[3].gyro_z, -0.1);
  // Truth from the CAN speed interpolated at the sweep: front sweep 2 at 0.160 s, v = 5.16.
  const Eigen::Vector3d expected = radar_velocity_on_vehicle(kFront, 5.16, -0.1);
  EXPECT_NEAR((rig.radars[0].truth[2].velocity - expected).norm(), 0.0, 1e-9);
  fs::remove_all(root);
}

std::string nuscenes_error(const fs::path& root) {
  return rave::test::input_error_of(
      [&] { io::read_all(*io::open_source("nuscenes:" + root.string() + ":scene-0001:front")); });
}

TEST(NuScenes, AMissingTableNamesTheFile) {
  const fs::path root = fresh_folder("ns_no_table");
  write_nuscenes(small_scene(), root);
  fs::remove(root / "v1.0-mini" / "sample_data.json");
  EXPECT_NE(nuscenes_error(root).find("sample_data.json: cannot open the file"), std::string::npos)
      << nuscenes_error(root);
  fs::remove_all(root);
}

TEST(NuScenes, AFieldOfTheWrongTypeNamesTheRecordAndTheKey) {
  const fs::path root = fresh_folder("ns_wrong_type");
  write_nuscenes(small_scene(), root);
  const fs::path table = root / "v1.0-mini" / "calibrated_sensor.json";
  std::string text = read_bytes(table);
  text.replace(text.find("\"translation\": ["), 16, "\"translation\": \"front\", \"x\": [");
  write_file(table, text);
  EXPECT_NE(
      nuscenes_error(root).find("calibrated_sensor.json: record 0 (token 'calib_RADAR_FRONT'): key "
                                "'translation': expected an array of 3 numbers, found the string"),
      std::string::npos)
      << nuscenes_error(root);
  fs::remove_all(root);
}

TEST(NuScenes, ATruncatedPcdNamesTheFile) {
  const fs::path root = fresh_folder("ns_truncated");
  write_nuscenes(small_scene(), root);
  const fs::path pcd = root / "sweeps" / "RADAR_FRONT" / "sd4.pcd";
  const std::string bytes = read_bytes(pcd);
  write_file(pcd, bytes.substr(0, bytes.size() - 7));
  EXPECT_NE(
      nuscenes_error(root).find("sd4.pcd: expected 6 points of 35 bytes after the header, found"),
      std::string::npos)
      << nuscenes_error(root);
  fs::remove_all(root);
}

TEST(NuScenes, ASampleDataRowPointingAtAMissingFileNamesTheRowAndTheFile) {
  const fs::path root = fresh_folder("ns_missing_pcd");
  write_nuscenes(small_scene(), root);
  fs::remove(root / "sweeps" / "RADAR_FRONT" / "sd6.pcd");
  EXPECT_NE(nuscenes_error(root).find(
                "sample_data.json: record 6 (token 'sd6'): key 'filename': expected an "
                "existing PCD file, found"),
            std::string::npos)
      << nuscenes_error(root);
  fs::remove_all(root);
}

TEST(NuScenes, AnUnknownSceneOrChannelIsRefusedWithTheChoices) {
  const fs::path root = fresh_folder("ns_names");
  write_nuscenes(small_scene(), root);
  try {
    io::open_source("nuscenes:" + root.string() + ":scene-0042:front");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "expected a scene named 'scene-0042' in scene.json, found none (e.g. "
                  "scene-0001, scene-9999)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(io::parse_nuscenes_spec("nuscenes:/x:scene-0001:RADAR_TOP"), InputError);
  EXPECT_THROW(io::parse_nuscenes_spec("nuscenes:/x"), InputError);
  EXPECT_EQ(io::parse_nuscenes_spec("nuscenes:/x:scene-1:RADAR_BACK_LEFT").channel, "rear_left");
  EXPECT_THROW(io::open_source("nuscenes:" + root.string() + ":scene-0001:rear_right"), InputError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace rave::test
