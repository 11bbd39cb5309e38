// core/ros/estimator_node.hpp - rave_ros_node: a ROS 1 adapter over rave::ScanStream.
//
//   scan (PointCloud2) -> decode (io/pointcloud2) -> bounded queue -> ScanStream -> twist, ...
//   imu (Imu, optional) -> angular rate buffer ------------------------------------^ body_twist
//
// Threads: roscpp's network thread receives each cloud and decodes and checks it in the same
// thread (inline_callback_queue.hpp: no hand-off to a spinner). Then, when no scan waits, no
// estimate is running and the pipeline is not slow (below), it estimates and
// publishes the scan itself: no thread wakes up between a cloud's arrival and its twist, and
// the twist is written by that same thread. Otherwise the scan goes on the queue, and one
// estimator thread takes scans off it. Either way one scan is estimated at a time, in arrival
// order. A slow pipeline (over the budget, e.g. MLESAC with many hypotheses) therefore stops the
// network thread for kSlowEstimatesForHandOff scans at most, and from then on the queue policy
// decides:
// Queue policy: at most ~queue_size scans wait; when a scan arrives at a full queue the OLDEST
// waiting scan is dropped (counted as queue_dropped): under a burst the estimator skips ahead to
// the newest data instead of falling behind, and the scans it does estimate stay in time order.
// Warm-up (~warm_up_lead > 0, warm_up.hpp): shortly before the next cloud is due, the network
// thread (woken by a timerfd in roscpp's poll set) takes the last cloud it estimated through the
// node's path once more: decode, a second pipeline, the twist built and serialized but not sent.
// The next cloud, on that same thread, then finds that code in the caches. The second pipeline's
// results are thrown away; the twists are the first one's, bit for bit.
// The main thread spins the global queue: the diagnostics timer only.
// Malformed clouds (a layout defect, a NaN value, no points) are counted by kind, logged at most
// every 5 s, and get no output; an empty cloud still takes its place in the sequence (as offline,
// where it is a `failed` row) so the scans after it use the same random streams as offline.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include <array>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "body_frame.hpp"
#include "inline_callback_queue.hpp"
#include "node_options.hpp"
#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/scan_stream.hpp"
#include "warm_up.hpp"

namespace rave::ros_node {

// Malformed kinds: the layout defects of io::CloudDefect, then these two.
inline constexpr std::size_t kNonFinite = io::kCloudDefects, kEmpty = io::kCloudDefects + 1;
inline constexpr std::size_t kMalformedKinds = io::kCloudDefects + 2;

// The CPU time [s] of one estimate (stream and publish) under which the network thread may run
// the next one itself. Far above the ~15 us of RANSAC + LS on 300 detections, and short enough
// that a cloud arriving meanwhile waits less than a radar's frame period.
inline constexpr double kInlineBudget = 1e-3;
// The pipeline counts as slow (scans go to the estimator thread) after this many estimates in a
// row over the budget: one slow estimate is more often a stall (the first call's page faults, a
// virtual machine's CPU taken away, which the thread's CPU clock counts) than a slow pipeline.
inline constexpr int kSlowEstimatesForHandOff = 3;

// Everything /diagnostics reports, since the start.
struct NodeCounts {
  uint64_t received = 0;
  std::array<uint64_t, kMalformedKinds> malformed{};
  uint64_t zero_stamps = 0;  // header stamp 0: the receipt time was used
  uint64_t queue_dropped = 0;
  uint64_t estimated_on_receipt = 0;  // by the network thread (the rest: the estimator thread)
  uint64_t twists = 0;
  uint64_t imu_missing = 0;  // body twist not published: no IMU sample near the scan
  uint64_t warm_ups = 0;     // runs of the warm-up pipeline (warm_up.hpp)
  StreamStatistics stream;
  // Since the last report: estimated scans and their latency (receipt to twist published).
  uint64_t window_scans = 0;
  double window_latency_sum_us = 0.0, window_latency_max_us = 0.0;
};

class EstimatorNode {
 public:
  // Reads the parameters, loads the pipeline, subscribes and starts the estimator thread.
  // Throws InputError on a bad parameter or config.
  EstimatorNode(ros::NodeHandle node, ros::NodeHandle private_node);
  ~EstimatorNode();
  EstimatorNode(const EstimatorNode&) = delete;
  EstimatorNode& operator=(const EstimatorNode&) = delete;

 private:
  struct Pending {
    Scan scan;
    std_msgs::Header header;
    ros::WallTime received;
  };

  void on_cloud(const sensor_msgs::PointCloud2::ConstPtr& cloud);
  void on_imu(const sensor_msgs::Imu::ConstPtr& imu);
  bool decode(const sensor_msgs::PointCloud2& cloud, Scan& scan);
  void count_malformed(std::size_t kind, const std::string& why);
  bool claim_inline_estimate();
  void enqueue(Pending&& pending);
  void estimate_loop();
  void estimate(const Pending& pending);
  void keep_for_warm_up(const sensor_msgs::PointCloud2::ConstPtr& cloud,
                        const std_msgs::Header& header);
  void warm_up();
  void publish(const Pending& pending, const StreamResult& result);
  void publish_body_twist(const Pending& pending, const ScanEstimate& estimate);
  void report(diagnostic_updater::DiagnosticStatusWrapper& status);

  NodeOptions options_;
  Config config_;
  PluginRegistry registry_;
  ScanStream stream_;                      // only the thread that set estimating_
  std::optional<ScanStream> warm_stream_;  // ~warm_up_lead > 0: only the warm-up timer's thread
  Scan warm_scan_;                         // the same
  ArrivalClock::Clock::duration warm_up_lead_{};  // options_.warm_up_lead, as the clock counts
  std::shared_ptr<WarmUpTimer> warm_up_timer_;
  InlineCallbackQueue receive_queue_;  // scan and imu: callbacks on roscpp's network thread
  ros::Subscriber cloud_sub_, imu_sub_;
  ros::Publisher twist_pub_, body_twist_pub_, inliers_pub_, outliers_pub_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diagnostics_timer_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable wake_;
  std::deque<Pending> queue_;
  bool estimating_ = false;         // a thread is in estimate(): stream_ is its
  int slow_estimates_ = 0;          // in a row, over kInlineBudget of CPU
  double last_estimate_cpu_ = 0.0;  // [s] of CPU, the last estimate
  bool stopping_ = false;
  NodeCounts counts_;
  AngularRateBuffer rates_;
  ArrivalClock arrivals_;                          // the receipts of clouds
  sensor_msgs::PointCloud2::ConstPtr warm_cloud_;  // the last cloud estimated on receipt
  std_msgs::Header warm_header_;                   // its header as the twist has it
  uint64_t warm_cloud_of_ = 0, warmed_ = 0;        // its receipt number; the last one warmed with
  std::thread estimator_;                          // last: started when everything else exists
};

}  // namespace rave::ros_node
