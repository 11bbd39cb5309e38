// Writes small ROS 1 bags for the bag reader's tests with the rosbag API itself.
//
// The interface is free of ROS types: the ROS message headers only compile as C++17
// (cmake/FindRosbag.cmake), so bag_writer.cpp is a C++17 library and the C++20 tests call it
// through this header.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace rave::test {

class BagWriter {
 public:
  // How the bag's chunks are stored (rosbag::compression::CompressionType).
  enum class Compression { none, bz2, lz4 };

  explicit BagWriter(const std::string& file, Compression compression = Compression::none);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // A PointCloud2 with float32 fields `fields` packed in order (point_step = 4 x fields, or
  // `point_step` when larger: padding after the fields), one row of `points` per point.
  void cloud(const std::string& topic, double header_stamp, double record_time,
             const std::vector<std::string>& fields, const std::vector<std::vector<float>>& points,
             unsigned point_step = 0);
  void twist_stamped(const std::string& topic, double stamp, const Eigen::Vector3d& v,
                     const Eigen::Vector3d& w);
  void twist_with_covariance(const std::string& topic, double stamp, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& w);
  void odometry(const std::string& topic, double stamp, const Eigen::Vector3d& v,
                const Eigen::Vector3d& w);
  void pose(const std::string& topic, double stamp, const Eigen::Vector3d& p,
            const Eigen::Quaterniond& q);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rave::test
