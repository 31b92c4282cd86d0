<?xml version="1.0"?>
<!-- The tag detector alone (ar_track_alvar's individualMarkersNoKinect interface):
     camera_image + camera_info -> ar_pose_marker, tf ar_marker_<id>, visualization_marker. -->
<launch>
  <arg name="camera_image" default="camera/image_raw" doc="sensor_msgs/Image topic of the camera"/>
  <arg name="camera_info" default="camera/camera_info" doc="sensor_msgs/CameraInfo topic of the camera"/>
  <arg name="output_frame" default="" doc="frame the tag poses are published in; empty = the image's frame"/>
  <arg name="marker_size" default="15.0" doc="[cm] edge of the tag's black square"/>
  <arg name="publish_ambiguous" default="" doc="true/false: also publish ambiguous poses with confidence 0; empty = as the YAML"/>
  <arg name="respawn" default="false" doc="roslaunch restarts the node when it dies"/>
  <arg name="config" default="$(find autocharge)/config/detector.yaml" doc="detector parameters (YAML)"/>

  <node pkg="autocharge" type="tag_detector" name="tag_detector" output="screen"
        respawn="$(arg respawn)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="marker_size" value="$(arg marker_size)"/>
    <param name="output_frame" value="$(arg output_frame)"/>
    <param if="$(eval publish_ambiguous != '')" name="publish_ambiguous" value="$(arg publish_ambiguous)"/>
    <remap from="camera_image" to="$(arg camera_image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>
</launch>
