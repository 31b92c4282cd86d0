# The robot's dimensions, shared by the nodes that need them (odometry, motor_controller).
# base.launch.xml loads this file into each node's private namespace before the node's own file.

# Wheel radius [m]. Default 0.0325 (65 mm wheels).
wheel_radius: 0.0325
# Distance between the two drive wheels' contact points [m]. Default 0.14.
wheel_separation: 0.14
# Encoder ticks counted per wheel revolution [ticks/rev]: the LM393 disc has 20 slots and the
# firmware (firmware/autocharge_base) counts both edges of each. Default 40. Odometry only.
ticks_per_revolution: 40
