<!-- The robot base: odometry (wheel_encoder -> odom, tf, wheel_speeds) and the PI wheel-speed
     controller (cmd_vel + wheel_speeds -> motor_pwm). Topics are relative: remap at the
     include site. Parameters come from the YAML files; to change one, pass a copy. -->
<launch>
  <arg name="robot_config" default="$(find autocharge)/config/robot.yaml"
       doc="YAML with the robot's ticks_per_revolution (wheel radius and separation: the robot_description URDF's)"/>
  <arg name="odometry_config" default="$(find autocharge)/config/odometry.yaml"
       doc="YAML of the odometry node's parameters (frames, publish_tf, max_interval, ...)"/>
  <arg name="motor_controller_config" default="$(find autocharge)/config/motor_controller.yaml"
       doc="YAML of the controller's parameters (kp, ki, deadband_pwm, cmd_timeout, ...)"/>
  <arg name="cmd_vel" default="cmd_vel"
       doc="velocity command topic the controller follows (geometry_msgs/Twist)"/>

  <node pkg="autocharge" type="odometry" name="odometry" output="screen">
    <rosparam file="$(arg robot_config)" command="load"/>
    <rosparam file="$(arg odometry_config)" command="load"/>
  </node>

  <node pkg="autocharge" type="motor_controller" name="motor_controller" output="screen">
    <rosparam file="$(arg robot_config)" command="load"/>
    <rosparam file="$(arg motor_controller_config)" command="load"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
