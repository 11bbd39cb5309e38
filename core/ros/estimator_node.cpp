#include "estimator_node.hpp"

#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "messages.hpp"

namespace rave::ros_node {

namespace {

constexpr const char* kMalformedNames[kMalformedKinds] = {
    "big_endian", "short_data", "bad_row_step", "missing_field",
    "bad_field",  "non_finite", "empty"};

const PluginRegistry& load_plugins(PluginRegistry& registry, const Config& config) {
  registry.load_path(PluginRegistry::search_path(&config));
  return registry;
}

std::optional<Eigen::Matrix3d> imu_rate_covariance(const sensor_msgs::Imu& imu) {
  const auto& c = imu.angular_velocity_covariance;
  bool all_zero = true;
  for (double v : c) all_zero = all_zero && v == 0.0;
  if (c[0] == -1.0 || all_zero) return std::nullopt;  // "unknown" in sensor_msgs/Imu
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) m(r, k) = c[static_cast<std::size_t>(3 * r + k)];
  }
  return m;
}

// A subscription whose callback runs on roscpp's network thread, over TCP_NODELAY.
template <class Message, class Callback>
ros::Subscriber subscribe_inline(ros::NodeHandle& node, const std::string& topic, Callback callback,
                                 InlineCallbackQueue& queue) {
  ros::SubscribeOptions options;
  options.init<Message>(topic, 1, callback);
  options.transport_hints = ros::TransportHints().tcpNoDelay();
  options.callback_queue = &queue;
  return node.subscribe(options);
}

// CPU time, not wall time: a thread preempted by other work has not found the pipeline slow.
double thread_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

EstimatorNode::EstimatorNode(ros::NodeHandle node, ros::NodeHandle private_node)
    : options_(read_node_options(private_node)),
      config_(load_config(options_.config)),
      stream_(config_, load_plugins(registry_, config_)),
      updater_(node, private_node) {
  if (options_.warm_up_lead > 0.0) {
    try {
      warm_up_timer_ = WarmUpTimer::start([this] { warm_up(); });
      warm_stream_.emplace(config_, registry_);
      warm_up_lead_ = std::chrono::duration_cast<ArrivalClock::Clock::duration>(
          std::chrono::duration<double>(options_.warm_up_lead));
    } catch (const std::runtime_error& e) {  // the node works without: say so, go on
      ROS_WARN("rave_ros_node: %s; running without the warm-up (~warm_up_lead)", e.what());
    }
  }
  // Received on roscpp's network thread (receive_queue_): the node's queue (enqueue) is the only
  // one where scans wait, and its drops are counted.
  cloud_sub_ = subscribe_inline<sensor_msgs::PointCloud2>(
      node, "scan", [this](const sensor_msgs::PointCloud2::ConstPtr& c) { on_cloud(c); },
      receive_queue_);
  if (options_.use_imu) {
    imu_sub_ = subscribe_inline<sensor_msgs::Imu>(
        node, "imu", [this](const sensor_msgs::Imu::ConstPtr& imu) { on_imu(imu); },
        receive_queue_);
  }
  twist_pub_ = node.advertise<geometry_msgs::TwistWithCovarianceStamped>("twist", 100);
  if (!options_.body_frame_id.empty()) {
    body_twist_pub_ = node.advertise<geometry_msgs::TwistWithCovarianceStamped>("body_twist", 100);
  }
  if (options_.publish_clouds) {
    inliers_pub_ = node.advertise<sensor_msgs::PointCloud2>("inliers", 10);
    outliers_pub_ = node.advertise<sensor_msgs::PointCloud2>("outliers", 10);
  }
  updater_.setHardwareID("rave");
  updater_.add("estimator", this, &EstimatorNode::report);
  diagnostics_timer_ =
      node.createWallTimer(ros::WallDuration(options_.diagnostics_period),
                           [this](const ros::WallTimerEvent&) { updater_.force_update(); });
  estimator_ = std::thread(&EstimatorNode::estimate_loop, this);
  ROS_INFO("rave_ros_node: pipeline %s, fields from %s, queue of %d", options_.config.c_str(),
           options_.fields.origin.c_str(), options_.queue_size);
}

EstimatorNode::~EstimatorNode() {
  // First: no callback may run on the network thread once the members below start to go.
  cloud_sub_.shutdown();
  imu_sub_.shutdown();
  if (warm_up_timer_) warm_up_timer_->stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  estimator_.join();
}

void EstimatorNode::count_malformed(std::size_t kind, const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.malformed[kind];
  }
  ROS_WARN_THROTTLE(5.0, "rave_ros_node: malformed cloud on %s (%s): %s; no estimate",
                    cloud_sub_.getTopic().c_str(), kMalformedNames[kind], why.c_str());
}

// The scan of a cloud, or false (counted) when it is malformed.
bool EstimatorNode::decode(const sensor_msgs::PointCloud2& cloud, Scan& scan) {
  try {
    const io::CloudDecoder decoder(cloud, options_.fields);
    const io::SkippedPoints skipped = decoder.decode(scan);
    if (skipped.non_finite > 0 && !options_.drop_invalid_points) {
      count_malformed(kNonFinite, std::to_string(skipped.non_finite) +
                                      " point(s) with a NaN or infinite value "
                                      "(~drop_invalid_points drops them instead)");
      return false;
    }
  } catch (const io::CloudLayoutError& e) {
    count_malformed(static_cast<std::size_t>(e.defect()), e.what());
    return false;
  }
  // Counted, but kept: offline an empty scan is a `failed` row that takes its scan index.
  if (static_cast<uint64_t>(cloud.width) * cloud.height == 0) count_malformed(kEmpty, "no points");
  return true;
}

void EstimatorNode::on_cloud(const sensor_msgs::PointCloud2::ConstPtr& cloud) {
  Pending pending;
  pending.received = ros::WallTime::now();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.received;
    arrivals_.arrived(ArrivalClock::Clock::now());
  }
  if (!decode(*cloud, pending.scan)) return;
  pending.header = cloud->header;
  if (pending.header.frame_id.empty()) pending.header.frame_id = options_.frame_id;
  if (pending.header.stamp.isZero()) {
    // Drivers that never stamp their clouds: the receipt time, as rosbag record's record time.
    pending.header.stamp = ros::Time::now();
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.zero_stamps;
  }
  pending.scan.stamp = pending.header.stamp.toSec();
  if (claim_inline_estimate()) {
    estimate(pending);
    if (warm_stream_) keep_for_warm_up(cloud, pending.header);
  } else {
    enqueue(std::move(pending));
  }
}

// True (and the estimator is this thread's) when nothing waits, nothing is being estimated and
// the pipeline is not slow: see the thread model in estimator_node.hpp.
bool EstimatorNode::claim_inline_estimate() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (estimating_ || !queue_.empty() || slow_estimates_ >= kSlowEstimatesForHandOff) return false;
  estimating_ = true;
  ++counts_.estimated_on_receipt;
  return true;
}

void EstimatorNode::enqueue(Pending&& pending) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    while (queue_.size() >= static_cast<std::size_t>(options_.queue_size)) {
      queue_.pop_front();
      ++counts_.queue_dropped;
    }
    queue_.push_back(std::move(pending));
  }
  wake_.notify_one();
}

void EstimatorNode::on_imu(const sensor_msgs::Imu::ConstPtr& imu) {
  AngularRate sample;
  sample.stamp = imu->header.stamp.toSec();
  sample.rate = {imu->angular_velocity.x, imu->angular_velocity.y, imu->angular_velocity.z};
  sample.covariance = imu_rate_covariance(*imu);
  if (!sample.rate.allFinite()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  rates_.add(sample);
}

void EstimatorNode::estimate_loop() {
  for (;;) {
    Pending pending;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || (!queue_.empty() && !estimating_); });
      if (stopping_) return;
      pending = std::move(queue_.front());
      queue_.pop_front();
      estimating_ = true;
    }
    estimate(pending);
  }
}

// Runs on whichever thread set estimating_ (on_cloud's or estimate_loop's), and releases it.
void EstimatorNode::estimate(const Pending& pending) {
  const double cpu_start = thread_cpu_seconds();
  const StreamResult& result = stream_.push(pending.scan);
  publish(pending, result);
  const double latency_us = (ros::WallTime::now() - pending.received).toSec() * 1e6;
  const double cpu = thread_cpu_seconds() - cpu_start;
  bool waiting = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    counts_.stream = stream_.statistics();
    if (result.estimated()) {
      ++counts_.window_scans;
      counts_.window_latency_sum_us += latency_us;
      counts_.window_latency_max_us = std::max(counts_.window_latency_max_us, latency_us);
    }
    slow_estimates_ = cpu > kInlineBudget ? slow_estimates_ + 1 : 0;
    last_estimate_cpu_ = cpu;
    estimating_ = false;
    waiting = !queue_.empty();
  }
  if (waiting) wake_.notify_one();  // queued while this thread estimated
}

// After an estimate on the network thread: the warm-up's next cloud is this one, and the timer is
// set for `~warm_up_lead` before the next cloud is due.
void EstimatorNode::keep_for_warm_up(const sensor_msgs::PointCloud2::ConstPtr& cloud,
                                     const std_msgs::Header& header) {
  std::optional<ArrivalClock::Clock::time_point> at;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    warm_cloud_ = cloud;
    warm_header_ = header;
    warm_cloud_of_ = counts_.received;
    at = arrivals_.warm_up_at(warm_up_lead_);
  }
  if (at) warm_up_timer_->arm(*at);
}

// On the network thread (the warm-up timer): the path of a cloud through the node, but for
// sending the twist, with the last cloud estimated and a second pipeline: decode, estimate,
// build and serialize the twist. Skipped when that cloud has been used already, a cloud is being
// estimated, the next one is due already (a late timer would then only delay it), or the last
// estimate took longer than the lead: a warm-up as long (it runs from cold caches too) could still
// be running when the next cloud arrives, which would then wait for it.
void EstimatorNode::warm_up() {
  sensor_msgs::PointCloud2::ConstPtr cloud;
  std_msgs::Header header;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto at = arrivals_.warm_up_at(warm_up_lead_);
    if (!at || !warm_cloud_ || warm_cloud_of_ == warmed_ || estimating_) return;
    if (slow_estimates_ > 0 || last_estimate_cpu_ > options_.warm_up_lead) return;
    warmed_ = warm_cloud_of_;
    if (ArrivalClock::Clock::now() >= *at + warm_up_lead_) return;
    cloud = warm_cloud_;
    header = warm_header_;
    ++counts_.warm_ups;
  }
  warm_scan_.clear();  // decode() appends
  try {
    io::CloudDecoder(*cloud, options_.fields).decode(warm_scan_);
  } catch (const io::CloudLayoutError&) {
    return;  // not the case: the cloud was decoded once already
  }
  warm_scan_.stamp = header.stamp.toSec();
  const StreamResult& result = warm_stream_->push(warm_scan_);
  if (!result.estimated() || !result.estimate.emitted()) return;
  const auto twist = twist_message(header, result.estimate.velocity, result.estimate.covariance);
  const ros::SerializedMessage bytes = ros::serialization::serializeMessage(twist);
  (void)bytes;
}

void EstimatorNode::publish(const Pending& pending, const StreamResult& result) {
  if (!result.estimated()) {
    ROS_WARN_THROTTLE(5.0, "rave_ros_node: scan at %.9f %s", pending.scan.stamp,
                      result.estimate.failure.c_str());
    return;
  }
  const ScanEstimate& e = result.estimate;
  // Only what the pipeline vouches for: a rejected or failed scan has no twist (diagnostics count
  // it).
  if (e.emitted()) {
    twist_pub_.publish(twist_message(pending.header, e.velocity, e.covariance));
    if (!options_.body_frame_id.empty()) publish_body_twist(pending, e);
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.twists;
  }
  if (options_.publish_clouds) {
    inliers_pub_.publish(detections_cloud(pending.header, pending.scan, e.inlier_mask, 1));
    outliers_pub_.publish(detections_cloud(pending.header, pending.scan, e.inlier_mask, 0));
  }
}

void EstimatorNode::publish_body_twist(const Pending& pending, const ScanEstimate& estimate) {
  AngularRate rate;  // w_b = 0 without an IMU
  if (options_.use_imu) {
    std::optional<AngularRate> nearest;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      nearest = rates_.nearest(pending.scan.stamp, options_.imu_max_age);
      if (!nearest) ++counts_.imu_missing;
    }
    if (!nearest) return;
    rate = *nearest;
  }
  // Unknown entries (vz in 2-D) stay unknown through the rotation: NaN spreads to what it touches.
  const BodyVelocity body =
      to_body_frame(estimate.velocity, estimate.covariance, options_.mount, rate);
  std_msgs::Header header = pending.header;
  header.frame_id = options_.body_frame_id;
  body_twist_pub_.publish(
      twist_message(header, body.velocity, body.covariance,
                    options_.use_imu ? std::optional<Eigen::Vector3d>(rate.rate) : std::nullopt,
                    rate.covariance));
}

void EstimatorNode::report(diagnostic_updater::DiagnosticStatusWrapper& status) {
  NodeCounts c;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    c = counts_;
    counts_.window_scans = 0;
    counts_.window_latency_sum_us = counts_.window_latency_max_us = 0.0;
  }
  uint64_t malformed = 0;
  for (uint64_t m : c.malformed) malformed += m;
  const uint64_t dropped_stamps = c.stream.dropped();
  status.summary(malformed + dropped_stamps + c.queue_dropped == 0
                     ? diagnostic_msgs::DiagnosticStatus::OK
                     : diagnostic_msgs::DiagnosticStatus::WARN,
                 malformed + dropped_stamps + c.queue_dropped == 0
                     ? "estimating"
                     : "estimating; some clouds dropped (see counts)");
  status.add("received", c.received);
  status.add("estimated", c.stream.estimated());
  status.add("twists", c.twists);
  for (int s = 0; s < 4; ++s)
    status.add(std::string("status ") + status_name(static_cast<EstimateStatus>(s)),
               c.stream.statuses[static_cast<std::size_t>(s)]);
  status.add("malformed", malformed);
  for (std::size_t k = 0; k < kMalformedKinds; ++k)
    status.add(std::string("malformed ") + kMalformedNames[k], c.malformed[k]);
  for (int v = 1; v < 4; ++v)
    status.add(std::string("dropped ") + verdict_name(static_cast<StreamVerdict>(v)),
               c.stream.verdicts[static_cast<std::size_t>(v)]);
  status.add("dropped queue_full", c.queue_dropped);
  status.add("estimated on receipt", c.estimated_on_receipt);
  status.add("zero stamps (receipt time used)", c.zero_stamps);
  status.add("imu missing", c.imu_missing);
  status.add("warm-ups", c.warm_ups);
  status.add("rate_hz", static_cast<double>(c.window_scans) / options_.diagnostics_period);
  status.add("latency_mean_us", c.window_scans > 0
                                    ? c.window_latency_sum_us / static_cast<double>(c.window_scans)
                                    : 0.0);
  status.add("latency_max_us", c.window_latency_max_us);
}

}  // namespace rave::ros_node
