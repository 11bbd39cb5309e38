// rave_ros_latency: publish -> twist received latency of rave_ros_node over the loopback.
//
//   rave_ros_latency [--rates 10,100,...] [--seconds S] [--detections N] [--config FILE]
//                    [--queue Q] [--receive inline|spinner] [--warm-up-lead S]
//
// Starts its own rosmaster on a free port and rave_ros_node (tests/ros/ros_harness.hpp), then
// for each rate publishes synthetic clouds of N detections (a moving radar, 10 % outliers: every
// scan gives an `ok` twist) for S seconds, and times each cloud from just before publish() to the
// twist's arrival (steady clock, one process): the time counts the cloud's serialization, both
// TCP hops, the node's decode, estimate and publish, and the twist's deserialization. "Arrival"
// is taken on roscpp's network thread as soon as the twist is read (--receive inline, the
// default: core/ros/inline_callback_queue.hpp), or in an AsyncSpinner's callback as a node with
// the global queue would see it (--receive spinner: one thread wake-up more). Prints one line
// per rate: sent, received, lost, median and p99 latency, the node's queue drops, and the node's
// own mean time from receipt to publish (from its diagnostics). Both connections use TCP_NODELAY.
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "inline_callback_queue.hpp"
#include "messages.hpp"
#include "rave/io/number_parse.hpp"
#include "rave/synthetic.hpp"
#include "ros_harness.hpp"

namespace {

using Clock = std::chrono::steady_clock;

sensor_msgs::PointCloud2 synthetic_cloud(std::size_t detections, uint64_t seed) {
  rave::synthetic::ScanSpec spec;
  spec.detections = detections;
  spec.velocity = Eigen::Vector3d(1.2, -0.3, 0.1);
  spec.outlier_fraction = 0.1;
  spec.seed = seed;
  const rave::Scan scan = rave::synthetic::make_scan(spec).scan;
  sensor_msgs::PointCloud2 cloud;
  const char* names[] = {"x", "y", "z", "intensity", "velocity"};
  for (uint32_t k = 0; k < 5; ++k)
    cloud.fields.push_back(rave::ros_node::float32_field(names[k], 4 * k));
  cloud.header.frame_id = "radar";
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(scan.size());
  cloud.point_step = 20;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(cloud.row_step);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float v[] = {float(scan.x[i]), float(scan.y[i]), float(scan.z[i]), 10.0f,
                       float(scan.doppler[i])};
    std::memcpy(cloud.data.data() + 20 * i, v, sizeof v);
  }
  return cloud;
}

struct Run {
  std::size_t sent = 0, received = 0;
  std::vector<double> latency_us;
};

// Publishes at `rate` for `seconds`; the stamp (1000 s + id x 0.1 s) identifies each cloud.
Run run_rate(ros::Publisher& pub, std::mutex& mutex, std::vector<Clock::time_point>& sent_at,
             std::vector<Clock::time_point>& received_at,
             const std::vector<sensor_msgs::PointCloud2>& clouds, double rate, double seconds,
             uint32_t& next_id) {
  const std::size_t count = static_cast<std::size_t>(rate * seconds);
  const uint32_t first = next_id;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  for (std::size_t k = 0; k < count; ++k, ++next_id) {
    std::this_thread::sleep_until(next);
    next += period;
    sensor_msgs::PointCloud2 cloud = clouds[k % clouds.size()];
    // 0.1 s apart whatever the rate: the feasibility filter's acceleration test sees a radar at 10
    // Hz.
    cloud.header.stamp = ros::Time(1000 + next_id / 10, (next_id % 10) * 100000000);
    {
      std::lock_guard<std::mutex> lock(mutex);
      sent_at[next_id] = Clock::now();
    }
    pub.publish(cloud);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last twists
  Run run;
  run.sent = count;
  std::lock_guard<std::mutex> lock(mutex);
  for (uint32_t id = first; id < next_id; ++id) {
    if (received_at[id] == Clock::time_point{}) continue;
    ++run.received;
    run.latency_us.push_back(
        std::chrono::duration<double, std::micro>(received_at[id] - sent_at[id]).count());
  }
  return run;
}

// The node's own time from a cloud's receipt to its twist's publish(): the latency_mean_us of the
// diagnostics reports from the `first` on, weighted by the scans each window estimated; -1 when
// none did. What the median above has beyond it is the two TCP hops and both processes' roscpp.
double node_mean_us(const rave::test::DiagnosticsProbe& diagnostics, std::size_t first) {
  const std::vector<double> latency = diagnostics.history("latency_mean_us");
  const std::vector<double> rate = diagnostics.history("rate_hz");  // scans per window, scaled
  double sum = 0.0, scans = 0.0;
  for (std::size_t k = first; k < std::min(latency.size(), rate.size()); ++k) {
    if (rate[k] <= 0.0) continue;
    sum += latency[k] * rate[k];
    scans += rate[k];
  }
  return scans > 0.0 ? sum / scans : -1.0;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

constexpr const char* kUsage =
    "usage: rave_ros_latency [--rates 10,100,...] [--seconds S] [--detections N] [--config FILE]\n"
    "                        [--queue Q] [--receive inline|spinner] [--warm-up-lead S]\n";

// A number > 0 (at most `limit`) of option `key`; throws std::invalid_argument naming both.
template <class T>
T positive(const std::string& key, const std::string& text, double limit) {
  const std::optional<T> value = rave::io::parse_number<T>(text);
  if (!value || !(*value > 0) || static_cast<double>(*value) > limit) {
    char most[32];
    std::snprintf(most, sizeof most, "%g", limit);
    throw std::invalid_argument(key + ": expected a number > 0 and <= " + most + ", found '" +
                                text + "'");
  }
  return *value;
}

std::vector<double> parse_rates(const std::string& text) {
  std::vector<double> rates;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = text.find(',', at);
    rates.push_back(positive<double>("--rates", text.substr(at, comma - at), 1e6));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return rates;
}

// The node's ~warm_up_lead [s]: 0 (off) to 0.1, as the node accepts it.
std::string warm_up_lead(const std::string& text) {
  const std::optional<double> value = rave::io::parse_number<double>(text);
  if (!value || !(*value >= 0.0 && *value <= 0.1)) {
    throw std::invalid_argument("--warm-up-lead: expected seconds from 0 (off) to 0.1, found '" +
                                text + "'");
  }
  return text;
}

struct Options {
  std::vector<double> rates = {10, 100, 200, 500, 1000, 2000};
  std::string config = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";
  std::string queue = "1";  // the node's ~queue_size
  std::string receive = "inline";
  std::string warm_up_lead;  // the node's ~warm_up_lead [s]; empty: the node's default
  double seconds = 10.0;
  std::size_t detections = 300;
};

// Throws std::invalid_argument naming the option and what was found.
Options parse_options(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; k += 2) {
    const std::string key = argv[k];
    if (k + 1 == argc) throw std::invalid_argument(key + ": expected a value, found none");
    const std::string value = argv[k + 1];
    if (key == "--rates")
      o.rates = parse_rates(value);
    else if (key == "--seconds")
      o.seconds = positive<double>(key, value, 3600.0);
    else if (key == "--detections")
      o.detections = positive<std::size_t>(key, value, 100000.0);
    else if (key == "--config")
      o.config = value;
    else if (key == "--queue")
      o.queue = std::to_string(positive<int>(key, value, 100000.0));
    else if (key == "--receive" && (value == "inline" || value == "spinner"))
      o.receive = value;
    else if (key == "--warm-up-lead")
      o.warm_up_lead = warm_up_lead(value);
    else
      throw std::invalid_argument("unknown option " + key + " " + value);
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--help") == 0 || std::strcmp(argv[k], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  Options options;
  try {
    options = parse_options(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rave_ros_latency: %s\n%s", e.what(), kUsage);
    return 2;
  }
  rave::test::RosWorld world("rave_latency");
  ros::NodeHandle node;
  std::size_t total = 0;
  for (double r : options.rates) total += static_cast<std::size_t>(r * options.seconds);
  std::mutex mutex;
  std::vector<Clock::time_point> sent_at(total + 2), received_at(total + 2);
  rave::test::DiagnosticsProbe diagnostics(node);
  rave::ros_node::InlineCallbackQueue inline_queue;
  ros::SubscribeOptions twist_options;
  twist_options.init<geometry_msgs::TwistWithCovarianceStamped>(
      "/twist", 10000, [&](const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& t) {
        const auto now = Clock::now();
        const uint32_t id = (t->header.stamp.sec - 1000) * 10 + t->header.stamp.nsec / 100000000;
        std::lock_guard<std::mutex> lock(mutex);
        if (id < received_at.size()) received_at[id] = now;
      });
  twist_options.transport_hints = ros::TransportHints().tcpNoDelay();
  if (options.receive == "inline") twist_options.callback_queue = &inline_queue;
  ros::Subscriber sub = node.subscribe(twist_options);
  ros::Publisher pub = node.advertise<sensor_msgs::PointCloud2>("/radar", 1000);
  std::map<std::string, std::string> parameters = {{"config", options.config},
                                                   {"fields", "ti_mmwave"},
                                                   {"diagnostics_period", "0.5"},
                                                   {"queue_size", options.queue}};
  if (!options.warm_up_lead.empty()) parameters["warm_up_lead"] = options.warm_up_lead;
  world.start_node(parameters, {"scan:=/radar"});
  if (!rave::test::spin_until(
          [&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; },
          std::chrono::seconds(30))) {
    std::fprintf(stderr, "rave_ros_latency: the node did not connect\n");
    return 1;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::vector<sensor_msgs::PointCloud2> clouds;
  for (uint64_t s = 0; s < 50; ++s) clouds.push_back(synthetic_cloud(options.detections, 100 + s));
  uint32_t next_id = 1;
  std::printf(
      "rate_hz,seconds,detections,sent,received,lost,median_us,p99_us,node_queue_dropped,"
      "node_mean_us,node_warm_ups\n");
  for (double rate : options.rates) {
    std::this_thread::sleep_for(std::chrono::milliseconds(600));  // a fresh diagnostics report
    const double dropped_before = std::max(0.0, diagnostics.value("dropped queue_full"));
    const double warm_ups_before = std::max(0.0, diagnostics.value("warm-ups"));
    const std::size_t reports_before = diagnostics.reports();
    const Run run =
        run_rate(pub, mutex, sent_at, received_at, clouds, rate, options.seconds, next_id);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    std::printf("%g,%g,%zu,%zu,%zu,%zu,%.1f,%.1f,%.0f,%.1f,%.0f\n", rate, options.seconds,
                options.detections, run.sent, run.received, run.sent - run.received,
                percentile(run.latency_us, 0.5), percentile(run.latency_us, 0.99),
                diagnostics.value("dropped queue_full") - dropped_before,
                node_mean_us(diagnostics, reports_before),
                diagnostics.value("warm-ups") - warm_ups_before);
    std::fflush(stdout);
  }
  spinner.stop();
  sub.shutdown();  // before inline_queue goes
  return 0;
}
