<?xml version="1.0"?>
<!-- The docking robot (thesis 4.1.1): a small 2WD kit robot, chassis box, two driven wheels at
     the front, an idle caster sphere at the rear, and a camera on a short mast at the front.

     Frames (REP 120): the root base_footprint is base_link projected onto the floor; it has no
     mass, as KDL (robot_state_publisher) wants of a root, and odometry moves it (odom ->
     base_footprint). The simulation loads the robot from base_link down.
     Dimensions [m] (base_link = middle of the wheel axle, at axle height; x forward, y left, z up):
       wheels      diameter 0.065, width 0.026, separation 0.140 (centre to centre)
       chassis     box 0.20 x 0.10 x 0.05, spans x -0.15 .. +0.05, z -0.0175 .. +0.0325
       caster      sphere radius 0.015 at x = -0.12 (frictionless in the simulation)
       camera_link box 0.02 x 0.06 x 0.025 at (0.04, 0, 0.0875): optical centre 0.12 above the
                   floor (= the tag centre height); the robot's front (chassis and camera) is
                   at x = +0.05
       charging_link  receiver under the chassis at (-0.05, 0, -0.0175), 0.09 behind the camera
     Total mass 0.97 kg. Plain URDF (no xacro); inertias of boxes, cylinders and spheres by hand. -->
<robot name="autocharge_robot">
  <material name="chassis_blue"><color rgba="0.15 0.3 0.7 1"/></material>
  <material name="tyre_black"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="caster_grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="camera_dark"><color rgba="0.2 0.2 0.2 1"/></material>

  <link name="base_footprint"/>
  <!-- base_link at axle height: the wheel radius above the floor -->
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.0325" rpy="0 0 0"/>
  </joint>

  <!-- base_link carries the chassis and the camera mast (0.80 kg, box 0.20 x 0.10 x 0.05). -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.05 0 0.0075" rpy="0 0 0"/>
      <mass value="0.80"/>
      <!-- box: ixx = m (y^2 + z^2) / 12, iyy = m (x^2 + z^2) / 12, izz = m (x^2 + y^2) / 12 -->
      <inertia ixx="8.3333e-4" ixy="0" ixz="0" iyy="2.8333e-3" iyz="0" izz="3.3333e-3"/>
    </inertial>
    <visual>
      <origin xyz="-0.05 0 0.0075" rpy="0 0 0"/>
      <geometry><box size="0.20 0.10 0.05"/></geometry>
      <material name="chassis_blue"/>
    </visual>
    <collision>
      <origin xyz="-0.05 0 0.0075" rpy="0 0 0"/>
      <geometry><box size="0.20 0.10 0.05"/></geometry>
    </collision>
    <!-- camera mast: 0.02 x 0.02, from the chassis top (z 0.0325) to the camera (z 0.075) -->
    <visual>
      <origin xyz="0.04 0 0.05375" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0425"/></geometry>
      <material name="camera_dark"/>
    </visual>
    <collision>
      <origin xyz="0.04 0 0.05375" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.0425"/></geometry>
    </collision>
  </link>

  <!-- Wheels: joint axis +y, so a positive joint velocity rolls the robot forward (+x). The
       visual cylinder's own axis (z) is turned onto y by rpy = -pi/2 0 0. The collision is a
       sphere of the wheel's radius: one contact point in the tyre's centre plane. (pybullet's
       cylinder touches the floor at one rim edge, which moves the turning centre by half the
       wheel width: 13 mm of drift per radian turned.) -->
  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <!-- cylinder about y: iyy = m r^2 / 2, ixx = izz = m (3 r^2 + h^2) / 12 -->
      <inertia ixx="1.6020e-5" ixy="0" ixz="0" iyy="2.6406e-5" iyz="0" izz="1.6020e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0325" length="0.026"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0325"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.07 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.6020e-5" ixy="0" ixz="0" iyy="2.6406e-5" iyz="0" izz="1.6020e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0325" length="0.026"/></geometry>
      <material name="tyre_black"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.0325"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.07 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <!-- Idle caster at the rear: a sphere touching the floor (its centre 0.015 above it). -->
  <link name="caster">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <!-- solid sphere: i = 2 m r^2 / 5 -->
      <inertia ixx="1.8e-6" ixy="0" ixz="0" iyy="1.8e-6" iyz="0" izz="1.8e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="caster_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.12 0 -0.0175" rpy="0 0 0"/>
  </joint>

  <!-- Camera body (x forward, y left, z up), origin at the box centre = optical centre. -->
  <link name="camera_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.7604e-5" ixy="0" ixz="0" iyy="4.2708e-6" iyz="0" izz="1.6667e-5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.06 0.025"/></geometry>
      <material name="camera_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.06 0.025"/></geometry>
    </collision>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0.04 0 0.0875" rpy="0 0 0"/>
  </joint>

  <!-- Optical frame (REP 103): z forward, x right, y down. -->
  <link name="camera_link_optical">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/>
    <child link="camera_link_optical"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <!-- Wireless charging receiver under the chassis (thesis 6: the robot ends "above the virtual
       charging station"): its centre is what the simulation compares with the pad's centre.
       0.09 m behind the camera, at the chassis's underside. No mass of its own. -->
  <link name="charging_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
  </link>
  <joint name="charging_joint" type="fixed">
    <parent link="base_link"/>
    <child link="charging_link"/>
    <origin xyz="-0.05 0 -0.0175" rpy="0 0 0"/>
  </joint>
</robot>
