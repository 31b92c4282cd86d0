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

  <!-- Ambiguous poses (IPPE's two solutions indistinguishable, far away) are published with
       confidence 0: their position is good, their rotation may be mirrored. distance_angle uses
       only the position unless orientation_source is "tag", and then drops them. -->
  <include file="$(find autocharge)/launch/includes/detector.launch.xml">
    <arg name="camera_image" value="$(arg camera_image)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="output_frame" value="$(arg output_frame)"/>
    <arg name="marker_size" value="$(arg marker_size)"/>
    <arg name="publish_ambiguous" value="true"/>
  </include>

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
