<?xml version="1.0"?>
<package format="3">
  <name>autocharge</name>
  <version>0.1.0</version>
  <description>
    Autonomous docking of a small three-wheel differential-drive robot onto its charging
    station, guided by an AR tag: tag detector, distance/angle extraction, the two-phase
    docking controller, odometry, PI wheel-speed control, a rosserial-compatible serial bridge
    and Arduino firmware, and a pybullet simulation that stands in for Gazebo.
  </description>
  <maintainer email="dev@autocharge.invalid">autocharge developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>actionlib_msgs</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- pybullet and rosbags have no rosdep keys: they come from PyPI (requirements.txt). -->

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>liburdfdom-tools</test_depend>

  <export/>
</package>
