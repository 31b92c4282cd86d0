<?xml version="1.0"?>
<!-- Replay a recorded docking run in rviz, offline (no simulation):
     roslaunch autocharge replay.launch bag:=out/demo/sim_docking.bag
     One clock: the bag holds the bridge's /clock, played as a topic (rosbag play without
     its clock option, whose second clock makes tf jump back in time). The camera, recorded as
     camera/image_raw/compressed, is decoded back to camera/image_raw for rviz. rviz stays
     open after the bag has ended, on its last state; closing rviz ends the replay. -->
<launch>
  <arg name="bag" default="$(optenv HOME /tmp)/autocharge_sim_docking.bag"
       doc="bag file to replay (default: where sim_docking.launch record:=true writes it)"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="start" default="0.0" doc="[s] start this far into the bag"/>
  <arg name="pause" default="false" doc="start paused (space in the player's terminal, or the service play/pause_playback, resumes)"/>
  <arg name="decompress" default="true" doc="decode camera/image_raw/compressed to camera/image_raw (false for a bag that holds the raw images)"/>
  <arg name="rviz" default="true" doc="start rviz with rviz/docking.rviz"/>
  <arg name="rviz_config" default="$(find autocharge)/rviz/docking.rviz" doc="rviz configuration file"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find autocharge)/urdf/robot.urdf"/>
  <param name="station_description" textfile="$(find autocharge)/urdf/station.urdf"/>
  <!-- the bag holds /tf and /tf_static, so no robot_state_publisher is needed -->
  <arg name="play_options" value="$(eval '-r %s -s %s' % (rate, start) + (' --pause' if pause else ''))"/>
  <node pkg="rosbag" type="play" name="play" output="screen" required="$(eval not rviz)"
        args="$(arg play_options) $(arg bag)"/>
  <node if="$(arg decompress)" pkg="autocharge" type="image_decompressor" name="image_decompressor">
    <remap from="in" to="camera/image_raw/compressed"/>
    <remap from="out" to="camera/image_raw"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" required="true"
        args="-d $(arg rviz_config)"/>
</launch>
