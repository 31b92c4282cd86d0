cmake_minimum_required(VERSION 3.0.2)
project(autocharge)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs)

catkin_python_setup()

add_message_files(FILES
  DistanceAngle.msg
  AlvarMarker.msg
  AlvarMarkers.msg
  DockingState.msg
)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)

file(GLOB AUTOCHARGE_SCRIPTS ${PROJECT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${AUTOCHARGE_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch msg rviz urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
