#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>

#include "dataset_files.hpp"
#include "rave/error.hpp"
#include "rave/io/rig.hpp"
#include "tests/harness/file_bytes.hpp"

namespace rave::test {
namespace {

TEST(Rig, RadarVelocityIsTheLeverArmRotatedIntoTheRadar) {
  // A radar looking left (yaw = 90 deg) at (2, 1) on a car at 10 m/s turning at 0.5 rad/s:
  // in the car frame (10 - 0.5*1, 0.5*2) = (9.5, 1); the radar's x is the car's y.
  const Eigen::Vector3d v =
      radar_velocity_on_vehicle(make_mount("r", {2.0, 1.0, 0.0}, M_PI / 2), 10.0, 0.5);
  EXPECT_NEAR(v.x(), 1.0, 1e-12);
  EXPECT_NEAR(v.y(), -9.5, 1e-12);
  EXPECT_EQ(v.z(), 0.0);
}

TEST(Rig, VehicleIsInterpolatedAndHeldAtTheEnds) {
  const std::vector<io::VehicleSample> vehicle = {{1.0, 0, 0, 0, 2.0, 0.1},
                                                  {2.0, 0, 0, 0, 4.0, 0.3}};
  double v = 0, w = 0;
  io::interpolate_vehicle(vehicle, 1.25, v, w);
  EXPECT_NEAR(v, 2.5, 1e-12);
  EXPECT_NEAR(w, 0.15, 1e-12);
  io::interpolate_vehicle(vehicle, 0.0, v, w);
  EXPECT_EQ(v, 2.0);
  io::interpolate_vehicle(vehicle, 9.0, v, w);
  EXPECT_EQ(w, 0.3);
}

io::RigRecording two_radar_rig() {
  io::RigRecording rig;
  rig.name = "test";
  Scan scan;
  scan.stamp = 40.074918;
  scan.x = {12.3829, 0.1};
  scan.y = {-3.5541, 1.0 / 3.0};
  scan.z = {0.0, 0.0};
  scan.doppler = {-3.813, 2.0};
  scan.label = {0, 1};
  io::RadarRecording first, second;
  first.mounting = make_mount("radar1", {3.663, -0.873, 0.0}, -1.484186);
  first.scans.push_back(scan);
  first.truth.push_back({40.074918, {10.37958, -4.9102, 0.0}});
  second.mounting = make_mount("radar2", {3.0, 1.0, 2.0}, 0.0);
  second.truth.push_back({1.0, {1.0, 2.0, 0.0}});
  rig.radars.push_back(first);
  rig.radars.push_back(second);
  rig.vehicle = {{39.519994, 401.97, -2105.3601, 2.685014, 11.375, -0.066497}};
  rig.imu = {{0.5, 0.01, -0.4, 0.2}};
  return rig;
}

TEST(Rig, WrittenInTheCanonicalLayoutWithoutLosingDigits) {
  const fs::path dir = fresh_folder("rig_write");
  io::write_rig(two_radar_rig(), dir, "test rig");
  EXPECT_EQ(read_bytes(dir / "radar1" / "scans.csv"),
            "stamp,x,y,z,doppler,label\n40.074918,12.3829,-3.5541,0,-3.813,0\n"
            "40.074918,0.1,0.3333333333333333,0,2,1\n");
  EXPECT_EQ(read_bytes(dir / "vehicle.csv"),
            "stamp,x,y,yaw,v,yaw_rate\n39.519994,401.97,-2105.3601,2.685014,11.375,-0.066497\n");
  EXPECT_EQ(read_bytes(dir / "imu.csv"), "stamp,gyro_z,ax,ay\n0.5,0.01,-0.4,0.2\n");
  EXPECT_TRUE(fs::exists(dir / "radar2" / "truth.csv"));
  // radars.toml reads back as TOML with float mounting values.
  const toml::table radars = toml::parse_file((dir / "radars.toml").string());
  const toml::array& list = *radars["radar"].as_array();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].as_table()->at("folder").value<std::string>(), "radar2");
  EXPECT_EQ(list[1].as_table()->at("x").value<double>(), 3.0);
  EXPECT_TRUE(list[1].as_table()->at("z").is_floating_point());
  EXPECT_EQ(list[0].as_table()->at("yaw").value<double>(), -1.484186);
  // The one rig reader reads it back to the recording's mountings.
  const Rig mounts = load_rig(dir / "radars.toml");
  ASSERT_EQ(mounts.radars.size(), 2u);
  EXPECT_EQ(mounts.radars[0].translation, Eigen::Vector3d(3.663, -0.873, 0.0));
  EXPECT_EQ(mounts.radars[1].folder, dir / "radar2");
  // And the scans read back through the canonical reader to the same doubles.
  const auto back = io::read_all(*io::open_source(dir / "radar1"));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].y[1], 1.0 / 3.0);
  fs::remove_all(dir);
}

TEST(Rig, AnUnknownRadarListsTheRigsRadars) {
  try {
    io::find_radar(two_radar_rig(), "radar9");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "test: expected one of the radars radar1, radar2, found 'radar9'");
  }
}

}  // namespace
}  // namespace rave::test
