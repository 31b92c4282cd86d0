<?xml version="1.0"?>
<!-- The docking pipeline, the same in simulation and on the robot:
     tag_detector -> ar_pose_marker -> docking (the dock_robot / undock_robot actions) -> cmd_vel,
     and distance_angle (the thesis's measurement, for the record and the plots). -->
<launch>
  <arg name="camera_image" default="camera/image_raw" doc="sensor_msgs/Image topic of the camera"/>
  <arg name="camera_info" default="camera/camera_info" doc="sensor_msgs/CameraInfo topic of the camera"/>
  <arg name="output_frame" default="camera_link_optical" doc="frame the detector expresses tag poses in"/>
  <arg name="camera_frame" default="camera_link" doc="camera body frame (x forward, y left) distance_angle works in"/>
  <arg name="marker_size" default="15.0" doc="[cm] edge of the tag's black square"/>
  <arg name="marker_id" default="0" doc="id of the tag distance_angle measures (the docking node takes each dock's tag from the dock database)"/>
  <arg name="cmd_vel" default="cmd_vel" doc="geometry_msgs/Twist topic the docking node commands"/>
  <arg name="docking_config" default="$(find autocharge)/config/docking.yaml" doc="docking parameters (YAML)"/>
  <arg name="smooth_config" default="$(find autocharge)/config/docking_smooth.yaml" doc="parameters of the smooth controller (YAML)"/>
  <arg name="controller" default="smooth" doc="docking controller: smooth (the default: charges from the whole envelope) or thesis (the thesis's two-phase algorithm)"/>
  <arg name="docks_file" default="$(find autocharge)/config/docks.yaml" doc="dock database (YAML): every station's id, tag and geometry"/>
  <arg name="dock" default="" doc="dock id to dock at as soon as the node starts; empty = wait for a dock_robot goal"/>
  <arg name="ar_pose_marker" default="ar_pose_marker" doc="AlvarMarkers topic the docking node takes its camera frames from"/>
  <arg name="distance_angle_prefix" default="" doc="launch-prefix of the distance_angle node (the simulation nices it)"/>
  <arg name="detector_respawn" default="false" doc="roslaunch restarts the tag detector when it dies"/>
  <arg name="manage_detection" default="true" doc="the docking node turns the detector on (enable_detection) only while a goal runs; false: always on (a lockstep simulation, whose detector answers every frame)"/>
  <arg name="distance_angle" default="true" doc="run the distance_angle node (the thesis's measurement on its own topic, for the record and the plots; the docking node measures by itself)"/>

  <!-- Ambiguous poses (IPPE's two solutions indistinguishable, far away) are published with
       confidence 0: their position is good, their rotation may be mirrored. distance_angle uses
       only the position unless orientation_source is "tag", and then drops them. -->
  <include file="$(find autocharge)/launch/includes/detector.launch.xml">
    <arg name="camera_image" value="$(arg camera_image)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="output_frame" value="$(arg output_frame)"/>
    <arg name="marker_size" value="$(arg marker_size)"/>
    <arg name="publish_ambiguous" value="true"/>
    <arg name="respawn" value="$(arg detector_respawn)"/>
  </include>

  <node if="$(arg distance_angle)" pkg="autocharge" type="distance_angle" name="distance_angle" output="screen"
        launch-prefix="$(arg distance_angle_prefix)">
    <rosparam command="load" file="$(find autocharge)/config/distance_angle.yaml"/>
    <param name="marker_id" value="$(arg marker_id)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
  </node>

  <!-- The docking node measures the tag as distance_angle does: the same YAML, frames, tf. -->
  <node pkg="autocharge" type="docking" name="docking" output="screen">
    <rosparam command="load" file="$(arg docking_config)"/>
    <rosparam command="load" file="$(arg smooth_config)" ns="smooth"/>
    <rosparam command="load" file="$(find autocharge)/config/distance_angle.yaml" ns="measurement"/>
    <param name="measurement/camera_frame" value="$(arg camera_frame)"/>
    <param name="controller" value="$(arg controller)"/>
    <param name="docks_file" value="$(arg docks_file)"/>
    <param name="dock_on_start" value="$(arg dock)"/>
    <param name="manage_detection" value="$(arg manage_detection)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <remap from="ar_pose_marker" to="$(arg ar_pose_marker)"/>
  </node>
</launch>
