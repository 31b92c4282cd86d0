<?xml version="1.0"?>
<!-- The docking pipeline, the same in simulation and on the robot:
     tag_detector -> ar_pose_marker -> distance_angle -> docking -> cmd_vel. -->
<launch>
  <arg name="camera_image" default="camera/image_raw" doc="sensor_msgs/Image topic of the camera"/>
  <arg name="camera_info" default="camera/camera_info" doc="sensor_msgs/CameraInfo topic of the camera"/>
  <arg name="output_frame" default="camera_link_optical" doc="frame the detector expresses tag poses in"/>
  <arg name="camera_frame" default="camera_link" doc="camera body frame (x forward, y left) distance_angle works in"/>
  <arg name="marker_size" default="15.0" doc="[cm] edge of the tag's black square"/>
  <arg name="marker_id" default="0" doc="id of the station's tag"/>
  <arg name="cmd_vel" default="cmd_vel" doc="geometry_msgs/Twist topic the docking node commands"/>
  <arg name="docking_config" default="$(find autocharge)/config/docking.yaml" doc="docking parameters (YAML)"/>

  <node pkg="autocharge" type="tag_detector" name="tag_detector" output="screen">
    <rosparam command="load" file="$(find autocharge)/config/detector.yaml"/>
    <param name="marker_size" value="$(arg marker_size)"/>
    <param name="output_frame" value="$(arg output_frame)"/>
    <remap from="camera_image" to="$(arg camera_image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>

  <node pkg="autocharge" type="distance_angle" name="distance_angle" output="screen">
    <rosparam command="load" file="$(find autocharge)/config/distance_angle.yaml"/>
    <param name="marker_id" value="$(arg marker_id)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
  </node>

  <node pkg="autocharge" type="docking" name="docking" output="screen">
    <rosparam command="load" file="$(arg docking_config)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
