<?xml version="1.0"?>
<!-- Replay a recorded docking run in rviz, offline (no simulation):
     roslaunch autocharge replay.launch bag:=out/demo/sim_docking.bag -->
<launch>
  <arg name="bag" doc="bag file to replay (recorded with sim_docking.launch record:=true)"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="rviz" default="true" doc="start rviz with rviz/docking.rviz"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find autocharge)/urdf/robot.urdf"/>
  <param name="station_description" textfile="$(find autocharge)/urdf/station.urdf"/>
  <!-- the bag holds /tf and /tf_static, so no robot_state_publisher is needed -->
  <node pkg="rosbag" type="play" name="play" args="--clock -r $(arg rate) $(arg bag)" required="true"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find autocharge)/rviz/docking.rviz"/>
</launch>
