#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "bag_writer.hpp"
#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/synthetic.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave::io {
namespace {

namespace fs = std::filesystem;

fs::path bag_test_file(const std::string& name) {
  return rave::test::scratch_root() / ("bag_" + name);
}

std::string bag_source_error(const fs::path& file, const SourceOptions& options) {
  return rave::test::input_error_of([&] { open_source(file, options); }, "no error");
}

bool has_note(const ScanSource& source, const std::string& text) {
  for (const auto& n : source.notes()) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(BagSource, TiMmwavePresetMapsVelocityAndIntensityAndFallsBackToRecordTime) {
  const fs::path file = bag_test_file("ti.bag");
  {
    test::BagWriter bag(file.string());
    // ti_mmwave layout: x, y, z, (pad), intensity, velocity, point_step 32 as in the real bag.
    bag.cloud("/ti/pcl", 0.0, 50.0, {"x", "y", "z", "pad", "intensity", "velocity"},
              {{1, 0, 0, 0, 12, -0.5f}, {0, 2, 0, 0, 20, 0.25f}, {0, 0, 0, 0, 5, 1.0f}}, 32);
    bag.cloud("/ti/pcl", 0.0, 50.1, {"x", "y", "z", "pad", "intensity", "velocity"},
              {{3, 1, 1, 0, 9, 0.0f}}, 32);
    bag.twist_stamped("/other", 50.0, {1, 0, 0}, {0, 0, 0});
  }
  SourceOptions options;
  options.topic = "/ti/pcl";
  options.fields = "ti_mmwave";
  const auto source = open_source(file, options);
  const auto scans = read_all(*source);
  ASSERT_EQ(scans.size(), 2u);
  ASSERT_EQ(scans[0].size(), 2u);  // the point at the origin is dropped
  EXPECT_DOUBLE_EQ(scans[0].stamp, 50.0);
  EXPECT_NEAR(scans[1].stamp, 50.1, 1e-9);
  EXPECT_FLOAT_EQ(scans[0].doppler[0], -0.5f);
  EXPECT_FLOAT_EQ(scans[0].snr[1], 20.0f);
  EXPECT_FLOAT_EQ(scans[1].z[0], 1.0f);
  EXPECT_TRUE(has_note(*source, "header stamp 0; their stamp is the bag's record time"));
  EXPECT_TRUE(has_note(*source, "dropped 1 point(s)"));
  // No truth topic given: the bag's only twist topic is the truth, and a note says so; "none"
  // reads none.
  EXPECT_NE(source->truth(), nullptr);
  EXPECT_TRUE(has_note(*source,
                       "ground truth from the only twist/odometry/pose topic, /other "
                       "(geometry_msgs/TwistStamped)"));
  options.truth_topic = kNoTruthTopic;
  EXPECT_EQ(open_source(file, options)->truth(), nullptr);
  fs::remove(file);
}

TEST(BagSource, IrsAndColoradarPresetsAndAutoDetection) {
  const fs::path file = bag_test_file("irs.bag");
  {
    test::BagWriter bag(file.string());
    bag.cloud("/irs", 7.0, 9.0, {"x", "y", "z", "snr_db", "noise_db", "v_doppler_mps"},
              {{1, 1, 0, 30, 3, 0.7f}});
    bag.cloud("/coloradar", 7.0, 9.0, {"x", "y", "z", "intensity", "range", "doppler"},
              {{1, 1, 0, 4, 1.4f, -0.3f}});
  }
  SourceOptions irs;
  irs.topic = "/irs";  // no --fields: detected from the field names
  const auto a = open_source(file, irs);
  const auto sa = read_all(*a);
  ASSERT_EQ(sa.size(), 1u);
  EXPECT_DOUBLE_EQ(sa[0].stamp, 7.0);  // header stamp, not the record time
  EXPECT_FLOAT_EQ(sa[0].doppler[0], 0.7f);
  EXPECT_FLOAT_EQ(sa[0].snr[0], 30.0f);
  EXPECT_TRUE(has_note(*a, "match the preset 'irs'"));
  SourceOptions coloradar;
  coloradar.topic = "/coloradar";
  coloradar.fields = "coloradar";
  const auto sb = read_all(*open_source(file, coloradar));
  EXPECT_FLOAT_EQ(sb[0].doppler[0], -0.3f);
  EXPECT_FLOAT_EQ(sb[0].snr[0], 4.0f);
  fs::remove(file);
}

TEST(BagSource, UserErrorsNameTopicFieldAndWhatWasFound) {
  const fs::path file = bag_test_file("errors.bag");
  {
    test::BagWriter bag(file.string());
    bag.cloud("/radar", 1.0, 1.0, {"x", "y", "z", "intensity", "velocity"}, {{1, 0, 0, 1, 1}});
    bag.cloud("/radar2", 1.0, 1.0, {"x", "y", "z", "intensity", "velocity"}, {{1, 0, 0, 1, 1}});
    bag.twist_stamped("/twist", 1.0, {1, 0, 0}, {0, 0, 0});
  }
  SourceOptions o;
  EXPECT_NE(bag_source_error(file, o).find(
                "expected --topic (the bag has 2 sensor_msgs/PointCloud2 topics)"),
            std::string::npos);
  o.topic = "/twist";
  const std::string wrong_type = bag_source_error(file, o);
  EXPECT_NE(wrong_type.find("topic '/twist': expected a sensor_msgs/PointCloud2 topic, found "
                            "geometry_msgs/TwistStamped"),
            std::string::npos)
      << wrong_type;
  EXPECT_NE(wrong_type.find("/radar (sensor_msgs/PointCloud2)"), std::string::npos) << wrong_type;
  o.topic = "/radar";
  o.fields = "irs";
  const std::string missing = bag_source_error(file, o);
  EXPECT_NE(missing.find("expected the field 'v_doppler_mps' of the preset 'irs', found fields "
                         "x,y,z,intensity,velocity"),
            std::string::npos)
      << missing;
  o.fields = "velodyne";
  EXPECT_NE(bag_source_error(file, o).find(
                "--fields: expected one of irs, coloradar, ti_mmwave, found 'velodyne'"),
            std::string::npos);
  o.fields = "";
  o.truth_topic = "/radar2";
  EXPECT_NE(
      bag_source_error(file, o).find("truth topic '/radar2': expected geometry_msgs/TwistStamped"),
      std::string::npos);
  const fs::path not_a_bag = bag_test_file("text.bag");
  std::ofstream(not_a_bag) << "hello";
  EXPECT_NE(bag_source_error(not_a_bag, {}).find("expected a ROS 1 bag"), std::string::npos);
  fs::remove(not_a_bag);
  fs::remove(file);
}

// Scans at 0.05 s steps; the truth topic at 0.1 s steps: scans between truth samples interpolate.
void write_truth_bag(const fs::path& file, const std::string& kind) {
  test::BagWriter bag(file.string());
  for (int k = 0; k < 10; ++k) {
    bag.cloud("/radar", 100.0 + 0.05 * k, 100.0 + 0.05 * k,
              {"x", "y", "z", "intensity", "velocity"},
              {{1, 0, 0, 1, 1}, {0, 1, 0, 1, 1}, {0, 0, 1, 1, 1}});
  }
  for (int k = 0; k < 6; ++k) {
    const double t = 100.0 + 0.1 * k;
    const Eigen::Vector3d v(1.0 + k, 0.0, 0.0), w(0.0, 0.0, 0.5);
    if (kind == "twist") bag.twist_stamped("/truth", t, v, w);
    if (kind == "twist_cov") bag.twist_with_covariance("/truth", t, v, w);
    if (kind == "odom") bag.odometry("/truth", t, v, w);
  }
  if (kind == "pose") {
    // Straight line along world y at 2 m/s, body yawed 90 degrees: forward (body x) 2 m/s.
    for (int k = 0; k < 6; ++k) {
      const double t = 100.0 + 0.1 * k;
      bag.pose(
          "/truth", t, {0.0, 2.0 * (t - 100.0), 0.0},
          Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ())));
    }
  }
}

TEST(BagSource, TruthFromTwistOdometryAndPoseTopicsInTheRadarFrame) {
  for (const std::string kind : {"twist", "twist_cov", "odom"}) {
    const fs::path file = bag_test_file(kind + ".bag");
    write_truth_bag(file, kind);
    SourceOptions o;
    o.topic = "/radar";
    o.truth_topic = "/truth";
    o.radar_translation = {0.0, 1.0, 0.0};  // lever arm: w x p = (-0.5, 0, 0)
    const auto source = open_source(file, o);
    read_all(*source);
    ASSERT_NE(source->truth(), nullptr) << kind;
    const auto& truth = *source->truth();
    ASSERT_EQ(truth.size(), 10u) << kind;  // all scans in [100.0, 100.5]
    EXPECT_NEAR(truth[1].stamp, 100.05, 1e-6) << kind;
    EXPECT_NEAR(truth[1].velocity.x(), 1.5 - 0.5, 1e-6) << kind;  // halfway between 1 and 2
    EXPECT_NEAR(truth[4].velocity.x(), 3.0 - 0.5, 1e-6) << kind;
    fs::remove(file);
  }
  const fs::path file = bag_test_file("pose.bag");
  write_truth_bag(file, "pose");
  SourceOptions o;
  o.topic = "/radar";
  o.truth_topic = "/truth";
  const auto source = open_source(file, o);
  read_all(*source);
  ASSERT_NE(source->truth(), nullptr);
  for (const TruthSample& t : *source->truth()) {
    EXPECT_NEAR(t.velocity.x(), 2.0, 1e-6);
    EXPECT_NEAR(t.velocity.y(), 0.0, 1e-6);
  }
  fs::remove(file);
}

TEST(BagSource, NonFiniteTruthIsAnErrorNamingTopicAndMessage) {
  const fs::path file = bag_test_file("nan_truth.bag");
  {
    test::BagWriter bag(file.string());
    bag.cloud("/radar", 100.0, 100.0, {"x", "y", "z", "intensity", "velocity"}, {{1, 0, 0, 1, 1}});
    bag.twist_stamped("/truth", 99.0, {1, 0, 0}, {0, 0, 0});
    bag.twist_stamped("/truth", 101.0, {NAN, 0, 0}, {0, 0, 0});
    bag.pose("/pose", 99.0, {0, 0, 0}, Eigen::Quaterniond::Identity());
    bag.pose("/pose", 101.0, {INFINITY, 0, 0}, Eigen::Quaterniond::Identity());
  }
  SourceOptions o;
  o.topic = "/radar";
  o.truth_topic = "/truth";
  EXPECT_NE(bag_source_error(file, o).find(
                "truth topic '/truth': message 1 (stamp 101.000000): expected a "
                "finite twist, found NaN or Inf"),
            std::string::npos)
      << bag_source_error(file, o);
  o.truth_topic = "/pose";
  EXPECT_NE(bag_source_error(file, o).find(
                "truth topic '/pose': message 1 (stamp 101.000000): expected a "
                "finite pose"),
            std::string::npos)
      << bag_source_error(file, o);
  fs::remove(file);
}

const fs::path kTiBag = test::shared_data_dir() / "ti_mmwave_rosbag/ti_mmwave_rospkg_demo.bag";

TEST(BagSource, RecordedTiMmwaveBagLoadsEveryScanAndPoint) {
  if (!fs::exists(kTiBag)) GTEST_SKIP() << "missing " << kTiBag;
  SourceOptions o;
  o.topic = "/ti_mmwave/radar_scan_pcl";
  o.fields = "ti_mmwave";
  const auto source = open_source(kTiBag, o);
  const auto scans = read_all(*source);
  std::size_t points = 0;
  for (const Scan& s : scans) points += s.size();
  EXPECT_EQ(scans.size(), 412u);
  EXPECT_EQ(points, 17872u);
  EXPECT_TRUE(has_note(*source, "412 of 412 scans have header stamp 0"));
  for (std::size_t k = 1; k < scans.size(); ++k) EXPECT_GE(scans[k].stamp, scans[k - 1].stamp);
}

TEST(BagSource, RaveEstimateRunsOnTheRecordedTiMmwaveBag) {
  if (!fs::exists(kTiBag)) GTEST_SKIP() << "missing " << kTiBag;
  const fs::path out = bag_test_file("est.csv");
  const std::string command =
      std::string(RAVE_EXECUTABLE) + " estimate --config " + RAVE_SOURCE_DIR +
      "/configs/default.toml --scans " + kTiBag.string() +
      " --topic /ti_mmwave/radar_scan_pcl --fields ti_mmwave --quiet --out " + out.string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(out);
  std::string line;
  std::size_t rows = 0, ok = 0;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("stamp,vx,vy,vz,status", 0), 0u);
  while (std::getline(in, line)) {
    ++rows;
    ok +=
        line.find(",ok,") != std::string::npos || line.find(",zero_velocity,") != std::string::npos;
  }
  EXPECT_EQ(rows, 412u);
  EXPECT_GT(ok, 300u);  // a handheld rig: most scans give an estimate
  fs::remove(out);
}

// An IRS-style run: 40 scans at 10 Hz (fields of the irs preset) of a static scene with 20 %
// outliers, seen from a radar moving at `velocity`, and the body's pose on /ground_truth/pose
// (radar = body frame). `extra_odometry` adds a second candidate truth topic, /odom.
void write_irs_run(const fs::path& file, const Eigen::Vector3d& velocity, bool extra_odometry) {
  test::BagWriter bag(file.string());
  for (int k = 0; k < 40; ++k) {
    const double t = 100.0 + 0.1 * k;
    synthetic::ScanSpec spec;
    spec.detections = 150;
    spec.velocity = velocity;
    spec.outlier_fraction = 0.2;
    spec.seed = 1000 + static_cast<uint64_t>(k);
    const Scan scan = synthetic::make_scan(spec).scan;
    std::vector<std::vector<float>> points;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      points.push_back({static_cast<float>(scan.x[i]), static_cast<float>(scan.y[i]),
                        static_cast<float>(scan.z[i]), static_cast<float>(scan.snr[i]), 3.0f,
                        static_cast<float>(scan.doppler[i])});
    }
    bag.cloud("/radar/scan", t, t, {"x", "y", "z", "snr_db", "noise_db", "v_doppler_mps"}, points);
  }
  for (int k = 0; k <= 50; ++k) {
    const double t = 99.9 + 0.1 * k;
    bag.pose("/ground_truth/pose", t, velocity * (t - 100.0), Eigen::Quaterniond::Identity());
    if (extra_odometry) bag.odometry("/odom", t, velocity, Eigen::Vector3d::Zero());
  }
}

// rave experiment configs/experiments/methods.toml --scans RUN.bag --fields irs: every method
// of the table, scored against the bag's own truth topic, in one command.
TEST(BagSource, MethodsTableFromAnIrsBagInOneCommand) {
  const Eigen::Vector3d velocity(1.5, -0.4, 0.2);
  const fs::path bag = bag_test_file("irs_run.bag"), out = bag_test_file("irs_results"),
                 log = bag_test_file("irs_log.txt");
  write_irs_run(bag, velocity, false);
  const std::string experiment = std::string(RAVE_EXECUTABLE) + " experiment " + RAVE_SOURCE_DIR +
                                 "/configs/experiments/methods.toml --scans " + bag.string() +
                                 " --fields irs --out " + out.string();
  ASSERT_EQ(std::system((experiment + " 2> " + log.string()).c_str()), 0)
      << rave::test::read_bytes(log);
  EXPECT_NE(
      rave::test::read_bytes(log).find("ground truth from the only twist/odometry/pose topic, "
                                       "/ground_truth/pose"),
      std::string::npos)
      << rave::test::read_bytes(log);
  std::ifstream csv(out / "results.csv");
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) f.push_back(cell);
    ASSERT_GT(f.size(), 14u) << line;
    ++rows;
    EXPECT_EQ(f[1], "bag_irs_run") << line;  // the sequence is named after its bag
    EXPECT_EQ(f[4], "40") << line;  // truth rows: every scan lies inside the poses' time span
    EXPECT_GE(std::stod(f[11]), 0.9) << line;  // coverage
    // 150 detections, Doppler noise 0.05 m/s: a few cm/s per axis at most; ransac_ls reaches
    // ~0.01 (the accuracy tests hold the precise figures).
    for (int axis = 12; axis <= 14; ++axis) EXPECT_LT(std::stod(f[axis]), 0.05) << line;
  }
  EXPECT_EQ(rows, 8);  // the methods table's pipelines
  EXPECT_NE(rave::test::read_bytes(out / "results.md").find("Methods"), std::string::npos);
  fs::remove_all(out);

  // Two candidate truth topics: no guess, a note naming both; --truth-topic picks one.
  write_irs_run(bag, velocity, true);
  ASSERT_EQ(std::system((experiment + " 2> " + log.string()).c_str()), 0)
      << rave::test::read_bytes(log);
  const std::string notes = rave::test::read_bytes(log);
  EXPECT_NE(notes.find("several candidate truth topics (/ground_truth/pose "
                       "(geometry_msgs/PoseStamped), /odom (nav_msgs/Odometry))"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("no ground truth; only timing is reported"), std::string::npos) << notes;
  fs::remove_all(out);
  ASSERT_EQ(std::system((experiment + " --truth-topic /odom 2> " + log.string()).c_str()), 0)
      << rave::test::read_bytes(log);
  std::ifstream again(out / "results.csv");
  std::getline(again, line);
  std::getline(again, line);
  EXPECT_NE(line.find(",40,"), std::string::npos) << line;  // truth rows from /odom
  fs::remove_all(out);
  fs::remove(bag);
  fs::remove(log);
}

}  // namespace
}  // namespace rave::io
