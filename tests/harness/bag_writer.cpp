// C++17: see bag_writer.hpp.
#include "bag_writer.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstring>

namespace rave::test {

struct BagWriter::Impl {
  rosbag::Bag bag;
};

namespace {

ros::Time time_of(double t) { return t == 0.0 ? ros::Time() : ros::Time(t); }

geometry_msgs::Twist twist_of(const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  geometry_msgs::Twist t;
  t.linear.x = v.x(), t.linear.y = v.y(), t.linear.z = v.z();
  t.angular.x = w.x(), t.angular.y = w.y(), t.angular.z = w.z();
  return t;
}

// Record time of a message without an own record time: its stamp, or 1 s for stamp 0.
ros::Time record_of(double stamp) { return ros::Time(stamp == 0.0 ? 1.0 : stamp); }

}  // namespace

BagWriter::BagWriter(const std::string& file, Compression compression)
    : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(file, rosbag::bagmode::Write);
  switch (compression) {
    case Compression::none:
      impl_->bag.setCompression(rosbag::compression::Uncompressed);
      break;
    case Compression::bz2:
      impl_->bag.setCompression(rosbag::compression::BZ2);
      break;
    case Compression::lz4:
      impl_->bag.setCompression(rosbag::compression::LZ4);
      break;
  }
}

BagWriter::~BagWriter() { close(); }

void BagWriter::close() {
  if (impl_ && impl_->bag.isOpen()) impl_->bag.close();
}

void BagWriter::cloud(const std::string& topic, double header_stamp, double record_time,
                      const std::vector<std::string>& fields,
                      const std::vector<std::vector<float>>& points, unsigned point_step) {
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = time_of(header_stamp);
  msg.header.frame_id = "radar";
  msg.height = 1;
  msg.width = static_cast<uint32_t>(points.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    sensor_msgs::PointField f;
    f.name = fields[i];
    f.offset = static_cast<uint32_t>(4 * i);
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.point_step = std::max<uint32_t>(static_cast<uint32_t>(4 * fields.size()), point_step);
  msg.row_step = msg.point_step * msg.width;
  msg.is_bigendian = false;
  msg.is_dense = true;
  msg.data.assign(static_cast<std::size_t>(msg.row_step), 0);
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::memcpy(msg.data.data() + p * msg.point_step, points[p].data(),
                4 * std::min(points[p].size(), fields.size()));
  }
  impl_->bag.write(topic, ros::Time(record_time), msg);
}

void BagWriter::twist_stamped(const std::string& topic, double stamp, const Eigen::Vector3d& v,
                              const Eigen::Vector3d& w) {
  geometry_msgs::TwistStamped msg;
  msg.header.stamp = time_of(stamp);
  msg.twist = twist_of(v, w);
  impl_->bag.write(topic, record_of(stamp), msg);
}

void BagWriter::twist_with_covariance(const std::string& topic, double stamp,
                                      const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  geometry_msgs::TwistWithCovarianceStamped msg;
  msg.header.stamp = time_of(stamp);
  msg.twist.twist = twist_of(v, w);
  impl_->bag.write(topic, record_of(stamp), msg);
}

void BagWriter::odometry(const std::string& topic, double stamp, const Eigen::Vector3d& v,
                         const Eigen::Vector3d& w) {
  nav_msgs::Odometry msg;
  msg.header.stamp = time_of(stamp);
  msg.child_frame_id = "body";
  msg.twist.twist = twist_of(v, w);
  msg.pose.pose.orientation.w = 1.0;
  impl_->bag.write(topic, record_of(stamp), msg);
}

void BagWriter::pose(const std::string& topic, double stamp, const Eigen::Vector3d& p,
                     const Eigen::Quaterniond& q) {
  geometry_msgs::PoseStamped msg;
  msg.header.stamp = time_of(stamp);
  msg.pose.position.x = p.x(), msg.pose.position.y = p.y(), msg.pose.position.z = p.z();
  msg.pose.orientation.w = q.w(), msg.pose.orientation.x = q.x();
  msg.pose.orientation.y = q.y(), msg.pose.orientation.z = q.z();
  impl_->bag.write(topic, record_of(stamp), msg);
}

}  // namespace rave::test
