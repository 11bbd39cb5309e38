<!-- rave_ros_node on a radar's PointCloud2 topic (README "Run it on a robot"):
       export ROS_PACKAGE_PATH=$PWD/build/ros:$ROS_PACKAGE_PATH      # the build's package "rave"
       roslaunch core/ros/launch/rave.launch scan:=/ti_mmwave/radar_scan_pcl fields:=ti_mmwave
     Every ~parameter of the node is documented in core/ros/node_options.hpp. -->
<launch>
  <arg name="scan" default="/radar/scan" doc="sensor_msgs/PointCloud2 topic of the radar"/>
  <arg name="fields" default="ti_mmwave" doc="field preset: irs, coloradar, ti_mmwave"/>
  <arg name="config" default="$(dirname)/../../../configs/default.toml" doc="the pipeline (TOML), as for rave estimate"/>
  <arg name="frame_id" default="radar" doc="the twist's frame when a cloud's frame_id is empty"/>
  <arg name="queue_size" default="1" doc="scans waiting for the estimator; beyond, the oldest is dropped"/>
  <arg name="publish_clouds" default="false" doc="also publish the inliers and outliers clouds"/>
  <arg name="body_frame_id" default="" doc="non-empty: also publish body_twist in this frame"/>
  <arg name="imu" default="" doc="sensor_msgs/Imu topic in the body frame (empty: none)"/>
  <arg name="warm_up_lead" default="0.0005" doc="s before the next cloud is due to warm the caches; 0: off"/>

  <node name="rave" pkg="rave" type="rave_ros_node" output="screen" required="true">
    <remap from="scan" to="$(arg scan)"/>
    <remap from="imu" to="$(arg imu)" if="$(eval imu != '')"/>
    <param name="config" value="$(arg config)"/>
    <param name="fields" value="$(arg fields)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
    <param name="publish_clouds" value="$(arg publish_clouds)"/>
    <param name="body_frame_id" value="$(arg body_frame_id)"/>
    <param name="use_imu" value="$(eval imu != '')"/>
    <param name="warm_up_lead" value="$(arg warm_up_lead)"/>
    <!-- The radar's mounting in the body frame: its origin [x, y, z] (m) and the rotation
         radar -> body [qx, qy, qz, qw]. -->
    <rosparam param="radar_translation">[0.0, 0.0, 0.0]</rosparam>
    <rosparam param="radar_rotation">[0.0, 0.0, 0.0, 1.0]</rosparam>
  </node>
</launch>
