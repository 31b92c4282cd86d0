<!-- The real robot: Arduino over the serial bridge, odometry and PI wheel-speed control, the
     robot model's tf, and the docking stack on a camera's image topics, with the dock_robot /
     undock_robot action servers (goals by hand: rosrun autocharge dock, see the README).
     e.g. roslaunch autocharge robot.launch port:=/dev/ttyACM0
          roslaunch autocharge robot.launch camera_image:=/usb_cam/image_rect
                    camera_info:=/usb_cam/camera_info -->
<launch>
  <arg name="port" default="/dev/ttyUSB0" doc="serial device of the Arduino"/>
  <arg name="baud" default="57600" doc="serial baud rate [bit/s] (the firmware's Serial.begin)"/>
  <arg name="camera_image" default="/zed/left/image_rect_color"
       doc="rectified camera image topic (sensor_msgs/Image), e.g. a ZED's left image"/>
  <arg name="camera_info" default="/zed/left/camera_info"
       doc="camera_info topic (sensor_msgs/CameraInfo) matching camera_image"/>
  <arg name="camera_frame" default="camera_link"
       doc="the camera's body frame (x forward, y left, as in urdf/robot.urdf)"/>
  <arg name="camera_optical_frame" default="camera_link_optical"
       doc="the camera's optical frame (z forward) the detector expresses tag poses in"/>
  <arg name="motor_controller_config" default="$(find autocharge)/config/motor_controller.yaml"
       doc="YAML of the PI controller: kp, ki, deadband_pwm (the thesis's motors start at 190)"/>
  <arg name="controller" default="smooth" doc="docking controller: smooth (the default: charges from the whole envelope) or thesis (the thesis's two-phase algorithm)"/>
  <arg name="docks_file" default="$(find autocharge)/config/docks.yaml" doc="dock database (YAML): every station's id, tag and geometry"/>
  <arg name="dock" default="" doc="dock id to dock at as soon as the robot starts; empty = wait for a dock_robot goal"/>
  <arg name="manage_detection" default="true" doc="the tag detector idles (enable_detection false) while no goal runs; false = it always processes images"/>

  <include file="$(find autocharge)/launch/includes/robot_base.launch.xml">
    <arg name="port" value="$(arg port)"/>
    <arg name="baud" value="$(arg baud)"/>
    <arg name="motor_controller_config" value="$(arg motor_controller_config)"/>
  </include>

  <param name="robot_description" textfile="$(find autocharge)/urdf/robot.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <include file="$(find autocharge)/launch/includes/docking_stack.launch.xml">
    <arg name="camera_image" value="$(arg camera_image)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
    <arg name="output_frame" value="$(arg camera_optical_frame)"/>
    <arg name="controller" value="$(arg controller)"/>
    <arg name="docks_file" value="$(arg docks_file)"/>
    <arg name="dock" value="$(arg dock)"/>
    <arg name="manage_detection" value="$(arg manage_detection)"/>
  </include>
  <!-- a real robot is not its model: the orientation fused from odometry and the tag's
       normals, the tag's tilt from its edges, the reprojection gate relative to its size
       (docs/reality.md; after the nodes' own YAMLs, so that these win) -->
  <rosparam command="load" file="$(find autocharge)/config/real_world.yaml"/>
</launch>
