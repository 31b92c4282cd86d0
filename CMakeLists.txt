cmake_minimum_required(VERSION 3.0.2)
project(autocharge)

find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs geometry_msgs message_generation std_msgs)

catkin_python_setup()

add_message_files(FILES
  AlvarMarker.msg
  AlvarMarkers.msg
  DistanceAngle.msg
  DockingState.msg
)
add_action_files(FILES
  Dock.action
  Undock.action
)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs geometry_msgs message_runtime std_msgs)

catkin_install_python(PROGRAMS
  scripts/benchmark
  scripts/distance_angle
  scripts/dock
  scripts/dock_monitor
  scripts/docking
  scripts/image_compressor
  scripts/image_decompressor
  scripts/make_tag
  scripts/motor_controller
  scripts/odometry
  scripts/plot_bag
  scripts/pybullet_bridge
  scripts/render_benchmark
  scripts/run_demo
  scripts/serial_bridge
  scripts/tag_detector
  scripts/teleop_keyboard
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY action config launch msg rviz urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
