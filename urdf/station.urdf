<?xml version="1.0"?>
<!-- The charging station on its wall, for the simulation and for rviz (station_description).

     Root frame `station`: on the floor below the tag centre, on the station's front face; x is
     the tag's outward normal, z up. In the world it sits at (x = -0.04, y = 0, z = 0), yaw = pi,
     so station x = world -x. Dimensions [m]:
       station box  0.04 deep (station x -0.04 .. 0) x 0.30 wide (y -0.15 .. 0.15) x 0.30 high
       wall         0.02 thick behind the station (world x 0 .. 0.02), 4.0 wide, 1.0 high
       tag          frame `tag` at (0, 0, 0.12) = the camera's optical-centre height; ar_track_alvar
                    convention: z out of the face (station x), x right as seen by a viewer facing
                    the tag (station y), y up (z). Black square 0.15, picture with its white
                    margin 0.1875 (urdf/meshes/tag.obj, DICT_APRILTAG_36h11 id 0), drawn 0.0005
                    in front of the face so it renders. The simulation resizes it to its
                    ~tag_size; this file shows the default. -->
<robot name="charging_station">
  <material name="station_grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="wall_beige"><color rgba="0.85 0.82 0.74 1"/></material>

  <!-- Root frame without mass (REP 120's base_footprint pattern: KDL takes no inertia on a
       root); the station box is the fixed child station_body. -->
  <link name="station"/>
  <joint name="station_body_joint" type="fixed">
    <parent link="station"/>
    <child link="station_body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="station_body">
    <inertial>
      <origin xyz="-0.02 0 0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <!-- box 0.04 x 0.30 x 0.30: ixx = m (y^2 + z^2) / 12, ... -->
      <inertia ixx="3.0e-2" ixy="0" ixz="0" iyy="1.5267e-2" iyz="0" izz="1.5267e-2"/>
    </inertial>
    <visual>
      <origin xyz="-0.02 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.04 0.30 0.30"/></geometry>
      <material name="station_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.02 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.04 0.30 0.30"/></geometry>
    </collision>
  </link>

  <link name="wall">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="28.333" ixy="0" ixz="0" iyy="1.6673" iyz="0" izz="26.667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 4.0 1.0"/></geometry>
      <material name="wall_beige"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 4.0 1.0"/></geometry>
    </collision>
  </link>
  <joint name="wall_joint" type="fixed">
    <parent link="station"/>
    <child link="wall"/>
    <origin xyz="-0.05 0 0.5" rpy="0 0 0"/>
  </joint>

  <link name="tag">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0005" rpy="0 0 0"/>
      <geometry><mesh filename="package://autocharge/urdf/meshes/tag.obj"/></geometry>
    </visual>
  </link>
  <!-- tag axes in station: x_tag = y, y_tag = z, z_tag = x -->
  <joint name="tag_joint" type="fixed">
    <parent link="station"/>
    <child link="tag"/>
    <origin xyz="0 0 0.12" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>
</robot>
