// rave_ros_node: radar ego-velocity from each PointCloud2 as it arrives
// (core/ros/estimator_node.hpp).
#include <ros/ros.h>

#include <exception>

#include "estimator_node.hpp"
#include "rave/error.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rave");
  try {
    rave::ros_node::EstimatorNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const rave::InputError& e) {
    ROS_FATAL("rave_ros_node: %s", e.what());
    return 1;
  }
  return 0;
}
