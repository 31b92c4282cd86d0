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
  <exec_depend>std_srvs</exec_depend>    <!-- pybullet_bridge's ~reset (Trigger) -->
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>roslaunch</exec_depend>  <!-- run_demo and benchmark start launches -->
  <exec_depend>genpy</exec_depend>      <!-- serial_bridge: rosserial's message classes -->
  <exec_depend>roslib</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- from PyPI through rosdep's pip keys (make setup pins them: requirements.txt) -->
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- python3-opencv is Debian 12's OpenCV 4.6, without cv2.aruco.ArucoDetector:
       autocharge.perception.tag_image takes cv2.aruco's older API there (make setup's venv pins
       opencv-python-headless, on the newer one) -->
  <!-- the firmware (make firmware, make upload). Not declared, having no rosdep key that
       resolves on Debian 12: arduino-core-avr (the Arduino core; rosdep's arduino-core is a
       package Debian 12 lacks), and for the tests simavr, libsimavr-dev, libelf-dev -->
  <exec_depend>gcc-avr</exec_depend>
  <exec_depend>avr-libc</exec_depend>
  <exec_depend>avrdude</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>liburdfdom-tools</test_depend>
  <test_depend>rosservice</test_depend>
  <!-- the replay test: rviz on a virtual display, screenshots through Xlib -->
  <test_depend>xvfb</test_depend>
  <test_depend>python3-xlib</test_depend>

  <export/>
</package>
