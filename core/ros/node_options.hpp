// core/ros/node_options.hpp - rave_ros_node's private parameters (see README "Run it on a robot").
#pragma once

#include <ros/node_handle.h>

#include <string>

#include "body_frame.hpp"
#include "rave/io/pointcloud2.hpp"

namespace rave::ros_node {

struct NodeOptions {
  std::string config;           // ~config: the pipeline's TOML file (as for rave estimate)
  io::CloudFieldMap fields;     // ~fields preset, or ~field_x ... ~field_snr, ~doppler_sign
  std::string frame_id;         // ~frame_id: the twist's frame when a cloud has none
  int queue_size = 1;           // ~queue_size: scans waiting for the estimator (oldest dropped)
  bool publish_clouds = false;  // ~publish_clouds: the `inliers` and `outliers` clouds
  bool drop_invalid_points =
      false;  // ~drop_invalid_points: NaN points dropped, as the bag reader does
  double diagnostics_period = 1.0;  // ~diagnostics_period [s]
  std::string body_frame_id;        // ~body_frame_id: non-empty publishes `body_twist`
  rave::RadarMount mount;           // ~radar_translation [x,y,z], ~radar_rotation [qx,qy,qz,qw]
  bool use_imu = false;             // ~use_imu: angular rate from the `imu` topic
  double imu_max_age = 0.05;  // ~imu_max_age [s]: the IMU sample must be this close to the scan
  // ~warm_up_lead [s]: warm the caches this long before the next cloud is due (warm_up.hpp); 0: off
  double warm_up_lead = 0.0005;
};

// Reads and checks every parameter; throws InputError naming the parameter, what was expected
// and what was found.
NodeOptions read_node_options(const ros::NodeHandle& private_node);

}  // namespace rave::ros_node
