// rave_ros_node against a real master: each TEST starts its own rosmaster on a free port and the
// node (tests/ros/ros_harness.hpp), publishes clouds, listens to twist and /diagnostics, and
// stops both by pid. ctest runs each TEST in its own process (one master per process).
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include "estimator_node.hpp"
#include "messages.hpp"
#include "rave/config.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/synthetic.hpp"
#include "ros_harness.hpp"
#include "tests/harness/sanitized.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave::test {
namespace {

namespace fs = std::filesystem;
using Twist = geometry_msgs::TwistWithCovarianceStamped;
constexpr const char* kTiTopic = "/ti_mmwave/radar_scan_pcl";

// The full recorded bag when the shared data is there (tests/harness/shared_data.hpp), else the
// excerpt in tests/data.
fs::path ti_bag() {
  const fs::path full = test::shared_data_dir() / "ti_mmwave_rosbag/ti_mmwave_rospkg_demo.bag";
  return fs::exists(full)
             ? full
             : fs::path(RAVE_TEST_DATA_DIR) / "ti_mmwave_excerpt/ti_mmwave_excerpt.bag";
}

std::string default_config() { return std::string(RAVE_SOURCE_DIR) + "/configs/default.toml"; }

struct TwistLog {
  std::vector<Twist> twists;
  ros::Subscriber sub;
  TwistLog(ros::NodeHandle& node, const std::string& topic) {
    sub = node.subscribe<Twist>(
        topic, 10000, [this](const Twist::ConstPtr& t) { twists.push_back(*t); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
};

bool connected(const ros::Publisher& pub, const TwistLog& log) {
  return pub.getNumSubscribers() > 0 && log.sub.getNumPublishers() > 0;
}

// What `rave estimate` computes on the bag (core/cli/estimate.cpp's loop), emitted scans only.
std::vector<ScanEstimate> offline_estimates(const fs::path& bag) {
  const Config config = load_config(default_config());
  PluginRegistry registry;
  registry.load_path(PluginRegistry::search_path(&config));
  Pipeline pipeline(config, registry);
  io::SourceOptions options;
  options.topic = kTiTopic;
  options.fields = "ti_mmwave";
  const auto source = io::open_source(bag, options);
  std::vector<ScanEstimate> emitted;
  Scan scan;
  for (uint64_t k = 0; source->next(scan); ++k) {
    ScanEstimate e = pipeline.process(scan, k);
    if (e.emitted()) emitted.push_back(std::move(e));
  }
  return emitted;
}

// A master and the node on the bag's topic (the default pipeline, the ti_mmwave fields, and
// `parameters`), a publisher and the twists' log.
struct TiNode {
  RosWorld world;
  ros::NodeHandle node;
  TwistLog log{node, "/twist"};
  DiagnosticsProbe diagnostics{node};
  ros::Publisher pub = node.advertise<sensor_msgs::PointCloud2>(kTiTopic, 1000);
  ChildProcess* rave = nullptr;

  TiNode(const std::string& name, std::map<std::string, std::string> parameters) : world(name) {
    parameters["config"] = default_config();
    parameters["fields"] = "ti_mmwave";
    parameters["diagnostics_period"] = "0.1";
    rave = &world.start_node(parameters, {std::string("scan:=") + kTiTopic});
  }
  bool connect() {
    return spin_until([&] { return connected(pub, log); }, std::chrono::seconds(30));
  }
  // Every cloud of the bag, `period` apart on a steady clock (none: a 1 ms spin between them).
  // The bag's header stamps are 0; the bag reader then takes the record time: published with it.
  std::size_t publish_bag(const fs::path& bag_file,
                          std::optional<std::chrono::milliseconds> period) {
    rosbag::Bag bag(bag_file.string());
    std::size_t published = 0;
    auto next = std::chrono::steady_clock::now();
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(kTiTopic))) {
      auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (!cloud) {
        ADD_FAILURE() << "message " << published << " is not a PointCloud2";
        break;
      }
      if (cloud->header.stamp.isZero()) cloud->header.stamp = m.getTime();
      if (period) std::this_thread::sleep_until(next += *period);
      pub.publish(cloud);
      ++published;
      if (!period) spin_until([] { return false; }, std::chrono::milliseconds(1));
    }
    if (bag_file.filename() == "ti_mmwave_rospkg_demo.bag") {
      EXPECT_EQ(published, 412u);
    }
    return published;
  }
  bool all_estimated(std::size_t published) {
    return spin_until(
        [&] { return diagnostics.value("estimated") == static_cast<double>(published); },
        std::chrono::seconds(60));
  }
};

// The twists against `rave estimate`'s emitted estimates on the bag, bit for bit.
void expect_offline_twists(const std::vector<Twist>& twists,
                           const std::vector<ScanEstimate>& offline) {
  ASSERT_EQ(twists.size(), offline.size());
  for (std::size_t k = 0; k < offline.size(); ++k) {
    const Twist& t = twists[k];
    const ScanEstimate& e = offline[k];
    EXPECT_EQ(t.header.stamp.toSec(), e.stamp) << k;
    EXPECT_EQ(t.twist.twist.linear.x, e.velocity.x()) << k;
    EXPECT_EQ(t.twist.twist.linear.y, e.velocity.y()) << k;
    EXPECT_EQ(t.twist.twist.linear.z, e.velocity.z()) << k;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(t.twist.covariance[static_cast<std::size_t>(6 * r + c)], e.covariance(r, c)) << k;
    }
    EXPECT_EQ(t.twist.covariance[21], 1e9);  // angular block unknown
    EXPECT_EQ(t.twist.covariance[3], 0.0);
  }
}

TEST(RosNode, TiMmwaveBagPublishedMessageByMessageGivesTheOfflineTwistsBitForBit) {
  const fs::path bag_file = ti_bag();
  TiNode ti("rave_test_ti", {{"queue_size", "1000"}});
  ASSERT_TRUE(ti.connect());
  const std::size_t published = ti.publish_bag(bag_file, std::nullopt);
  ASSERT_TRUE(ti.all_estimated(published))
      << "estimated " << ti.diagnostics.value("estimated") << " of " << published;
  const std::vector<ScanEstimate> offline = offline_estimates(bag_file);
  ASSERT_TRUE(
      spin_until([&] { return ti.log.twists.size() >= offline.size(); }, std::chrono::seconds(10)));
  expect_offline_twists(ti.log.twists, offline);
  EXPECT_EQ(ti.diagnostics.value("malformed"), 0.0);
  EXPECT_EQ(ti.diagnostics.value("dropped queue_full"), 0.0);
  // Which thread estimated a scan does not change its twist (checked above, bit for bit). The first
  // scan always finds the network thread free (nothing queued, no slow estimate before it), so it
  // is estimated on receipt; how many more are depends on the pipeline's speed against the 1 ms
  // inline budget, which is the latency benchmark's question (bench/ros_latency.cpp), not this
  // test's: under ASan the default pipeline takes 0.63 ms median and 4.7 ms at the p90 on the
  // excerpt, and with a second test running beside it fewer than half its scans stayed inline.
  EXPECT_GE(ti.diagnostics.value("estimated on receipt"), 1.0);
  EXPECT_LE(ti.diagnostics.value("estimated on receipt"), static_cast<double>(published));
  EXPECT_TRUE(ti.rave->running());
}

// With the warm-up (core/ros/warm_up.hpp) running between steady clouds, the twists are still
// those of `rave estimate`, bit for bit: the warm-up's pipeline is a second one. The whole bag at
// 40 Hz (10 s for the full bag's 412 clouds, 1.5 s for the excerpt's 60); a lead of 5 ms so that
// the warm-ups also run under the sanitizers, where an estimate takes 0.6-4.7 ms (a warm-up is
// skipped after an estimate longer than the lead).
TEST(RosNode, WarmUpsBetweenSteadyCloudsLeaveTheTwistsBitForBit) {
  const fs::path bag_file = ti_bag();
  TiNode ti("rave_test_warm", {{"warm_up_lead", "0.005"}});
  ASSERT_TRUE(ti.connect());
  const std::size_t published = ti.publish_bag(bag_file, std::chrono::milliseconds(25));
  ASSERT_TRUE(ti.all_estimated(published))
      << "estimated " << ti.diagnostics.value("estimated") << " of " << published;
  const std::vector<ScanEstimate> offline = offline_estimates(bag_file);
  ASSERT_TRUE(
      spin_until([&] { return ti.log.twists.size() >= offline.size(); }, std::chrono::seconds(10)));
  spin_until([] { return false; }, std::chrono::milliseconds(300));  // a report after the last
  // The first four clouds give no period yet; under load some warm-ups are skipped (a timer late
  // or an estimate over the lead). A quarter is far below what runs, far above none.
  EXPECT_GE(ti.diagnostics.value("warm-ups"), static_cast<double>(published) / 4.0);
  expect_offline_twists(ti.log.twists, offline);
  EXPECT_TRUE(ti.rave->running());
}

// A cloud in the ti_mmwave layout (x, y, z, pad, intensity, velocity; point_step 32).
sensor_msgs::PointCloud2 cloud_of(const Scan& scan, double stamp) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.stamp = ros::Time(stamp);
  cloud.header.frame_id = "radar";
  const std::pair<const char*, uint32_t> fields[] = {
      {"x", 0}, {"y", 4}, {"z", 8}, {"intensity", 16}, {"velocity", 20}};
  for (const auto& [name, offset] : fields)
    cloud.fields.push_back(ros_node::float32_field(name, offset));
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(scan.size());
  cloud.point_step = 32;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.assign(cloud.row_step, 0);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float v[] = {float(scan.x[i]),      float(scan.y[i]), float(scan.z[i]), 0.0f, 10.0f,
                       float(scan.doppler[i])};
    std::memcpy(cloud.data.data() + 32 * i, v, sizeof v);
  }
  return cloud;
}

Scan moving_scan(std::size_t detections, uint64_t seed) {
  synthetic::ScanSpec spec;
  spec.detections = detections;
  spec.velocity = Eigen::Vector3d(1.2, -0.3, 0.1);
  spec.outlier_fraction = 0.1;
  spec.seed = seed;
  return synthetic::make_scan(spec).scan;
}

TEST(RosNode, MalformedCloudsAndBadStampsAreCountedAndGetNoOutput) {
  RosWorld world("rave_test_malformed");
  ros::NodeHandle node;
  TwistLog log(node, "/twist");
  DiagnosticsProbe diagnostics(node);
  ros::Publisher pub = node.advertise<sensor_msgs::PointCloud2>("/radar", 100);
  ChildProcess& rave = world.start_node({{"config", default_config()},
                                         {"fields", "ti_mmwave"},
                                         {"queue_size", "100"},
                                         {"diagnostics_period", "0.1"}},
                                        {"scan:=/radar"});
  ASSERT_TRUE(spin_until([&] { return connected(pub, log); }, std::chrono::seconds(30)));

  std::vector<sensor_msgs::PointCloud2> clouds;
  const auto good = [&](double stamp) { return cloud_of(moving_scan(60, 7), stamp); };
  clouds.push_back(good(1.0));
  auto missing = good(1.1);
  missing.fields.pop_back();  // no velocity
  auto bad_type = good(1.2);
  bad_type.fields[4].datatype = 0;  // not a PointField type
  auto bad_rows = good(1.3);
  bad_rows.height = 2, bad_rows.width = 30, bad_rows.row_step = 100;  // rows overlap
  auto short_data = good(1.4);
  short_data.data.resize(short_data.data.size() - 1);
  auto big_endian = good(1.5);
  big_endian.is_bigendian = true;
  auto nan = good(1.6);
  const float not_a_number = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data.data() + 32 * 5 + 4, &not_a_number, 4);
  auto empty = good(1.7);
  empty.width = 0, empty.row_step = 0, empty.data.clear();
  for (auto* c : {&missing, &bad_type, &bad_rows, &short_data, &big_endian, &nan, &empty})
    clouds.push_back(*c);
  clouds.push_back(good(2.0));
  clouds.push_back(good(2.0));  // duplicate stamp
  clouds.push_back(good(1.9));  // out of order
  clouds.push_back(good(3.0));
  for (const auto& c : clouds) {
    pub.publish(c);
    spin_until([] { return false; }, std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(spin_until(
      [&] {
        return diagnostics.value("received") == 12.0 && diagnostics.value("estimated") == 4.0;
      },
      std::chrono::seconds(20)))
      << diagnostics.value("received") << " " << diagnostics.value("estimated");
  spin_until([] { return false; }, std::chrono::milliseconds(200));
  ASSERT_EQ(log.twists.size(), 3u);  // 1.0, 2.0, 3.0: only the good, in-order clouds
  EXPECT_EQ(log.twists[0].header.stamp.toSec(), 1.0);
  EXPECT_EQ(log.twists[1].header.stamp, ros::Time(2.0));
  EXPECT_EQ(log.twists[2].header.stamp, ros::Time(3.0));
  EXPECT_EQ(log.twists[0].header.frame_id, "radar");
  EXPECT_NEAR(log.twists[0].twist.twist.linear.x, 1.2, 0.1);
  for (const char* kind : {"missing_field", "bad_field", "bad_row_step", "short_data", "big_endian",
                           "non_finite", "empty"}) {
    EXPECT_EQ(diagnostics.value(std::string("malformed ") + kind), 1.0) << kind;
  }
  EXPECT_EQ(diagnostics.value("malformed"), 7.0);
  EXPECT_EQ(diagnostics.value("dropped duplicate_stamp"), 1.0);
  EXPECT_EQ(diagnostics.value("dropped out_of_order_stamp"), 1.0);
  EXPECT_EQ(diagnostics.value("status failed"), 1.0);  // the empty cloud: a failed scan, as offline
  EXPECT_EQ(diagnostics.value("twists"), 3.0);
  EXPECT_TRUE(rave.running()) << "the node died on a malformed cloud";
}

TEST(RosNode, BurstFasterThanTheEstimatorDropsTheOldestAndEstimatesTheNewest) {
  // MLESAC with 20000 hypotheses: several ms a scan, far slower than the burst arrives (2000
  // under the sanitizers are as slow).
  const fs::path config =
      fs::temp_directory_path() / ("rave_ros_burst_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(config) << "[rejector]\nplugin = \"mlesac\"\niterations = "
                        << (rave::test::kSanitized ? 2000 : 20000)
                        << "\n[solver]\nplugin = \"ls\"\n"
                        << "[pipeline]\nplugin_path = [\"" << RAVE_BUILD_PLUGIN_DIR << "\"]\n";
  RosWorld world("rave_test_burst");
  ros::NodeHandle node;
  TwistLog log(node, "/twist");
  DiagnosticsProbe diagnostics(node);
  ros::Publisher pub = node.advertise<sensor_msgs::PointCloud2>("/radar", 1000);
  ChildProcess& rave = world.start_node({{"config", config.string()},
                                         {"fields", "ti_mmwave"},
                                         {"queue_size", "2"},
                                         {"diagnostics_period", "0.1"}},
                                        {"scan:=/radar"});
  ASSERT_TRUE(spin_until([&] { return connected(pub, log); }, std::chrono::seconds(30)));
  constexpr int kBurst = 60;
  const sensor_msgs::PointCloud2 base = cloud_of(moving_scan(300, 3), 0.0);
  for (int k = 0; k < kBurst; ++k) {
    sensor_msgs::PointCloud2 c = base;
    c.header.stamp = ros::Time(10.0 + 0.01 * k);
    pub.publish(c);
  }
  ASSERT_TRUE(spin_until(
      [&] {
        return diagnostics.value("received") == kBurst &&
               diagnostics.value("estimated") + diagnostics.value("dropped queue_full") == kBurst;
      },
      std::chrono::seconds(60)))
      << diagnostics.value("received") << " " << diagnostics.value("estimated");
  spin_until([] { return false; }, std::chrono::milliseconds(200));
  const double dropped = diagnostics.value("dropped queue_full");
  EXPECT_GT(dropped, 0.0);
  // Over the inline budget: the network thread estimated the first scans only (until it knew the
  // pipeline was slow), then handed every scan to the estimator thread through the queue.
  EXPECT_LE(diagnostics.value("estimated on receipt"), ros_node::kSlowEstimatesForHandOff);
  EXPECT_EQ(static_cast<double>(log.twists.size()), kBurst - dropped);
  ASSERT_FALSE(log.twists.empty());
  // The newest scan is never the one dropped, and what is estimated stays in time order.
  EXPECT_EQ(log.twists.back().header.stamp, ros::Time(10.0 + 0.01 * (kBurst - 1)));
  for (std::size_t k = 1; k < log.twists.size(); ++k)
    EXPECT_LT(log.twists[k - 1].header.stamp, log.twists[k].header.stamp);
  EXPECT_TRUE(rave.running());
  fs::remove(config);
}

}  // namespace
}  // namespace rave::test
