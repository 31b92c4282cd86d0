<!-- The host half of the robot chain for the simavr bench: odometry and the PI wheel-speed
     controller from launch/includes/base.launch.xml with the robot's own configs, and the
     controller's dead-band feed-forward set to match the bench's supply. The bench and the
     serial bridge are started by the test node (or tools/measure_chain.py): the bridge's port
     is known only once the bench has printed its pty. -->
<launch>
  <arg name="deadband_pwm" default="101"
       doc="controller's dead-band feed-forward [PWM]: 101 for the bench at 7.4 V, 195 at 4.8 V, 0 = off"/>

  <include file="$(find autocharge)/launch/includes/base.launch.xml"/>
  <!-- after the include, so it overrides the value of config/motor_controller.yaml -->
  <param name="motor_controller/deadband_pwm" value="$(arg deadband_pwm)"/>
</launch>
