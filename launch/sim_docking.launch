<?xml version="1.0"?>
<!-- Simulated docking, headless by default: the pybullet bridge (robot, station, camera),
     robot_state_publisher, the docking pipeline and the ground-truth monitor.
     roslaunch autocharge sim_docking.launch start_y:=0.6 start_yaw:=-0.2 rviz:=true -->
<launch>
  <arg name="start_x" default="-2.6" doc="[m] start x of base_link in world (the tag is at x = -0.04, facing -x)"/>
  <arg name="start_y" default="0.6" doc="[m] start y of base_link in world (+y: left of the tag's perpendicular line, seen from the robot)"/>
  <arg name="start_yaw" default="-0.2" doc="[rad] start heading in world (0 faces the tag)"/>
  <arg name="gui" default="" doc="open pybullet's own window; empty: the bridge's YAMLs' (false)"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/docking.rviz"/>
  <arg name="record" default="false" doc="record a bag of the run"/>
  <arg name="bag" default="$(optenv HOME /tmp)/autocharge_sim_docking.bag" doc="bag file written when record:=true"/>
  <arg name="record_images" default="false" doc="also record camera/image_raw (about 9 MB per sim second at 640x480)"/>
  <arg name="record_compressed" default="true" doc="record the camera as camera/image_raw/compressed (JPEG in image_transport's format, about 0.1 MB per sim second; replay.launch shows it)"/>
  <arg name="distance_angle" default="$(arg record)" doc="run the distance_angle node (its topic is for the bag's plots; the docking node measures by itself): by default only when recording"/>
  <arg name="lockstep" default="" doc="sim time waits for the pipeline's answer to each camera frame (load-independent results); empty: the bridge's YAMLs' (true, config/sim_launch.yaml)"/>
  <arg name="lockstep_timeout" default="" doc="[s] wall clock a lockstep wait for the pipeline's answer lasts at most before sim time goes on (a test of a dead node may raise it, so that sim time stands while the node's death is noticed); empty: the bridge's YAMLs' (1.0)"/>
  <arg name="pace" default="" doc="target real-time factor: 1 real time, N faster, 0 as fast as possible; empty: the bridge's YAMLs' (0, config/sim_launch.yaml)"/>
  <arg name="camera_noise_stddev" default="" doc="gaussian pixel noise, on the 0..1 intensity scale; empty: the bridge's YAMLs' (0)"/>
  <arg name="camera_renderer" default="" doc="camera images from the fast exact renderer (fast) or pybullet's TinyRenderer (pybullet); empty: the bridge's YAMLs' (fast)"/>
  <arg name="camera_blur_sigma" default="" doc="[px] gaussian blur of the camera images, 0 = sharp; empty: the bridge's YAMLs' (0)"/>
  <arg name="camera_width" default="" doc="[px] camera image width; empty: the bridge's YAMLs' (640)"/>
  <arg name="camera_height" default="" doc="[px] camera image height; empty: the bridge's YAMLs' (480)"/>
  <arg name="seed" default="" doc="seed of the camera noise (and of the profile's draw when reality_seed is -1); empty: the bridge's YAMLs' (0)"/>
  <arg name="profile" default="" doc="how the world differs from the robot's belief: a profile of config/reality (ideal, calibrated, uncalibrated) or a profile YAML's path (docs/reality.md); empty: the bridge's YAMLs' (ideal)"/>
  <arg name="reality_seed" default="" doc="seed of the profile's draw (one attempt's factors), -1 = seed; empty: the bridge's YAMLs' (-1)"/>
  <arg name="sim_config" default="" doc="a YAML of the bridge's parameters (any key of config/sim.yaml) over config/sim.yaml and config/sim_launch.yaml; the arguments given win over it; empty: none"/>
  <arg name="result_file" default="" doc="JSON file the monitor writes the run's result to"/>
  <arg name="shutdown_on_result" default="false" doc="end the launch when the run has ended"/>
  <arg name="started_file" default="" doc="file the monitor writes when the docking has started (a launch that ends without it broke during start-up)"/>
  <arg name="time_limit" default="120.0" doc="[s] sim time allowed for the docking"/>
  <arg name="docking_config" default="$(find autocharge)/config/docking.yaml" doc="docking parameters (YAML)"/>
  <arg name="docks_file" default="$(find autocharge)/config/docks.yaml" doc="dock database the robot believes: the stations, their tags and charging pads (the docking node's)"/>
  <arg name="world_docks_file" default="$(arg docks_file)" doc="dock database of the world: where the stations, tags and pads truly are (the bridge's and the ground-truth monitor's)"/>
  <arg name="world_robot_urdf" default="$(find autocharge)/urdf/robot.urdf" doc="the world's robot (the bridge's robot_urdf); robot_description, what the pipeline believes, stays urdf/robot.urdf"/>
  <arg name="dock_id" default="station" doc="the dock to dock on (an id of docks_file)"/>
  <arg name="dock_on_start" default="true" doc="the docking node docks at dock_id on start-up (the demo); false = it waits for a goal (rosrun autocharge dock --id ...)"/>
  <arg name="controller" default="smooth" doc="docking controller: smooth (the default: charges from the whole envelope) or thesis (the thesis's two-phase algorithm)"/>
  <arg name="helper_prefix" default="nice -n 10" doc="launch-prefix of the nodes off the lockstep path: niced, their wake-ups (each message they are sent) do not take a core from the bridge, the detector and the docking node"/>
  <arg name="drive" default="ideal" doc="ideal: velocity-controlled wheels; firmware: the robot's firmware under simavr drives the wheels through the motor model, with the real serial_bridge, odometry and PI controller (docs/firmware_in_the_loop.md)"/>
  <arg name="odometry_source" default="" doc="odom from the true pose (world) or from the bridge's integrated wheel encoders (encoder; the docking then gets initial_orientation); empty: the bridge's YAMLs' (world; a profile with encoder_odometry true makes it encoder); drive firmware: always the odometry node's (external)"/>
  <!-- odom from the wheels (never ground truth) in every reality profile but ideal -->
  <arg name="odometry" value="$(eval odometry_source if odometry_source not in ('', 'world') else ('encoder' if profile not in ('', 'ideal') and odometry_source == '' else ''))"/>
  <arg name="chain_config" default="$(find autocharge)/config/chain_fixed.yaml" doc="drive firmware: the drive chain (supply, motors, PI gains, dead-band feed-forward): config/chain_fixed.yaml or config/chain_thesis.yaml"/>
  <arg name="serial_link" default="$(optenv ROS_HOME /tmp)/autocharge_base_sim" doc="drive firmware: path of the link to the simulated firmware's serial port"/>
  <arg name="camera_image" default="camera/image_raw" doc="image topic the detector reads (a test may put a relay between)"/>
  <arg name="camera_info" default="camera/camera_info" doc="camera_info topic the detector reads (a test may put a relay between)"/>
  <arg name="detector_respawn" default="false" doc="roslaunch restarts the tag detector when it dies"/>
  <arg name="manage_detection" default="false" doc="the docking node turns the detector on (enable_detection) only while a goal runs; keep false with lockstep (sim time waits for the detector's answer to every frame), true only with lockstep:=false"/>
  <arg name="bridge_clock" default="/clock" doc="topic the bridge publishes sim time on; every other node reads /clock (a test may put a relay between)"/>

  <param name="/use_sim_time" value="true"/>

  <include file="$(find autocharge)/launch/includes/sim.launch.xml">
    <arg name="start_x" value="$(arg start_x)"/>
    <arg name="start_y" value="$(arg start_y)"/>
    <arg name="start_yaw" value="$(arg start_yaw)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
    <arg name="lockstep_timeout" value="$(arg lockstep_timeout)"/>
    <arg name="pace" value="$(arg pace)"/>
    <arg name="camera_noise_stddev" value="$(arg camera_noise_stddev)"/>
    <arg name="camera_renderer" value="$(arg camera_renderer)"/>
    <arg name="camera_blur_sigma" value="$(arg camera_blur_sigma)"/>
    <arg name="camera_width" value="$(arg camera_width)"/>
    <arg name="camera_height" value="$(arg camera_height)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="reality_profile" value="$(arg profile)"/>
    <arg name="reality_seed" value="$(arg reality_seed)"/>
    <arg name="sim_config" value="$(arg sim_config)"/>
    <arg name="docks_file" value="$(arg world_docks_file)"/>
    <arg name="robot_urdf" value="$(arg world_robot_urdf)"/>
    <arg name="helper_prefix" value="$(arg helper_prefix)"/>
    <arg name="drive" value="$(arg drive)"/>
    <arg name="odometry_source" value="$(arg odometry)"/>
    <arg name="serial_link" value="$(arg serial_link)"/>
    <arg name="clock_topic" value="$(arg bridge_clock)"/>
  </include>

  <include file="$(find autocharge)/launch/includes/docking_stack.launch.xml">
    <arg name="docking_config" value="$(arg docking_config)"/>
    <arg name="controller" value="$(arg controller)"/>
    <arg name="docks_file" value="$(arg docks_file)"/>
    <arg name="dock" value="$(eval dock_id if dock_on_start else '')"/>
    <arg name="camera_image" value="$(arg camera_image)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="detector_respawn" value="$(arg detector_respawn)"/>
    <arg name="distance_angle" value="$(arg distance_angle)"/>
    <arg name="distance_angle_prefix" value="$(arg helper_prefix)"/>
    <arg name="manage_detection" value="$(arg manage_detection)"/>
  </include>

  <!-- drive firmware: after the nodes' own files, the chain's values override them -->
  <group if="$(eval drive == 'firmware')">
    <rosparam command="load" file="$(arg chain_config)"/>
  </group>
  <!-- odom not the world (drive firmware: the odometry node's; encoder: the bridge's wheel
       integration, in every reality profile but ideal), starting at the start pose: the
       thesis's initial_orientation (4.2.1) is then the start heading against facing the tag.
       The docking corrects the orientation from odometry by the tag's normals ("fused"): a
       real robot's odometry drifts in heading (a wheel 1 % larger turns it by about 4 deg per
       metre), and the thesis's orientation is never corrected by a fresh look at the tag -->
  <group if="$(eval drive == 'firmware' or odometry != '')">
    <param name="docking/measurement/initial_orientation" value="$(arg start_yaw)"/>
    <param name="distance_angle/initial_orientation" value="$(arg start_yaw)"/>
  </group>
  <!-- the real robot's settings (robot.launch's): the orientation fused from odometry and the
       tag's normals, the tag's tilt from its edges, the reprojection gate relative to its size -->
  <rosparam if="$(eval drive != 'firmware' and odometry != '')" command="load"
            file="$(find autocharge)/config/real_world.yaml"/>

  <node pkg="autocharge" type="dock_monitor" name="dock_monitor" output="screen"
        required="$(arg shutdown_on_result)" launch-prefix="$(arg helper_prefix)">
    <rosparam command="load" file="$(find autocharge)/config/dock_monitor.yaml"/>
    <param name="result_file" value="$(arg result_file)"/>
    <param name="shutdown_on_result" value="$(arg shutdown_on_result)"/>
    <param name="started_file" value="$(arg started_file)"/>
    <param name="time_limit" value="$(arg time_limit)"/>
    <!-- the monitor judges the world: the pads where they truly are, the robot as it is -->
    <param name="docks_file" value="$(arg world_docks_file)"/>
    <param name="robot_urdf" value="$(arg world_robot_urdf)"/>
    <param name="dock_id" value="$(arg dock_id)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find autocharge)/rviz/docking.rviz"/>

  <!-- not niced: the bridge's write of each 0.9 MB image waits for this node to read it -->
  <node if="$(eval record and record_compressed)" pkg="autocharge" type="image_compressor"
        name="image_compressor">
    <rosparam command="load" file="$(find autocharge)/config/image_compressor.yaml"/>
    <remap from="in" to="camera/image_raw"/>
    <remap from="out" to="camera/image_raw/compressed"/>
  </node>

  <arg name="topics" value="/clock /tf /tf_static odom ground_truth/odom ground_truth/contact ground_truth/charging battery_state cmd_vel
              ar_pose_marker distance_angle docking_state dock_result robot_path joint_states
              dock_robot/feedback dock_robot/result undock_robot/feedback undock_robot/result
              camera/camera_info visualization_marker"/>
  <arg name="camera_topics" value="$(eval ('camera/image_raw/compressed ' if record_compressed else '')
                                         + ('camera/image_raw' if record_images else ''))"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" launch-prefix="$(arg helper_prefix)"
        args="-O $(arg bag) $(arg topics) $(arg camera_topics)"/>
</launch>
