<!-- The robot base as on the real robot: the serial bridge to the Arduino, the battery monitor, odometry and the PI
     wheel-speed controller (base.launch.xml). robot.launch uses it on a real serial port, and
     sim_docking.launch with drive:=firmware on the pty of the simulated firmware. -->
<launch>
  <arg name="port" default="/dev/ttyUSB0" doc="serial device of the Arduino (or the simulated firmware's pty link)"/>
  <arg name="baud" default="57600" doc="serial baud rate [bit/s] (the firmware's Serial.begin)"/>
  <arg name="connect_delay" default="2.0" doc="[s] wait after opening the port (an UNO resets and runs its bootloader); 0 for a pty"/>
  <arg name="respawn" default="true" doc="restart the serial bridge when it dies (the real robot); false in a test"/>
  <arg name="motor_controller_config" default="$(find autocharge)/config/motor_controller.yaml"
       doc="YAML of the PI controller: kp, ki, deadband_pwm (the thesis's motors start at 190)"/>

  <node pkg="autocharge" type="serial_bridge" name="serial_bridge" output="screen"
        respawn="$(arg respawn)" respawn_delay="2">
    <rosparam file="$(find autocharge)/config/serial_bridge.yaml" command="load"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="connect_delay" value="$(arg connect_delay)"/>
  </node>

  <!-- the firmware's battery_voltage -> battery_state (charging: the docking's confirmation) -->
  <node pkg="autocharge" type="battery_monitor" name="battery_monitor" output="screen">
    <rosparam file="$(find autocharge)/config/battery_monitor.yaml" command="load"/>
  </node>

  <include file="$(find autocharge)/launch/includes/base.launch.xml">
    <arg name="motor_controller_config" value="$(arg motor_controller_config)"/>
  </include>
</launch>
