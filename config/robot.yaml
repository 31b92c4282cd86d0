# The robot's encoder, shared by the nodes that need it (odometry, motor_controller).
# base.launch.xml loads this file into each node's private namespace before the node's own file.
# The wheels' radius and separation are not here: both nodes read them from the robot URDF
# (the robot_description parameter, else urdf/robot.urdf; autocharge.robot_model), as
# diff_drive_controller does. A wheel_radius or wheel_separation [m] set here overrides the
# URDF's, with a warning when they differ.

# Encoder ticks counted per wheel revolution [ticks/rev]: the LM393 disc has 20 slots and the
# firmware (firmware/autocharge_base) counts both edges of each. Default 40. Odometry only.
ticks_per_revolution: 40
