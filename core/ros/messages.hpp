// core/ros/messages.hpp - rave's estimates as ROS messages.
//
// geometry_msgs/TwistWithCovarianceStamped: linear = the estimate, its 3x3 covariance in the
// linear block. What rave does not know is marked with kUnknownVariance on the diagonal (and 0
// off it), never NaN or -1: the angular block (a radar alone does not see rotation), vz of a 2-D
// scan, and any entry the solver left unknown. A huge variance is what consumers such as
// robot_localization read as "ignore this" (sensor_msgs/Imu's -1 convention is defined for that
// message only, and a -1 would make the covariance indefinite).
#pragma once

#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/PointCloud2.h>

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "rave/scan.hpp"

namespace rave::ros_node {

inline constexpr double kUnknownVariance = 1e9;

// `covariance` entries that are NaN become unknown; `angular` with its covariance when given.
geometry_msgs::TwistWithCovarianceStamped twist_message(
    const std_msgs::Header& header, const Eigen::Vector3d& linear,
    const Eigen::Matrix3d& covariance, const std::optional<Eigen::Vector3d>& angular = std::nullopt,
    const std::optional<Eigen::Matrix3d>& angular_covariance = std::nullopt);

// A float32 PointField of one value (what detections_cloud writes; tests and tools build clouds
// with it too).
sensor_msgs::PointField float32_field(const std::string& name, uint32_t offset);

// The detections of `scan` whose mask entry equals `keep` (1 inliers, 0 outliers), as a cloud
// with float32 fields x, y, z, doppler.
sensor_msgs::PointCloud2 detections_cloud(const std_msgs::Header& header, const Scan& scan,
                                          const std::vector<uint8_t>& mask, uint8_t keep);

}  // namespace rave::ros_node
