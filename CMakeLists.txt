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
add_service_files(FILES
  Teleport.srv
)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs geometry_msgs message_runtime std_msgs)

catkin_install_python(PROGRAMS
  scripts/battery_monitor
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
  scripts/soak
  scripts/tag_detector
  scripts/teleop_keyboard
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY action config launch msg rviz srv urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# the firmware's sources and Makefiles, to build and flash from the install space (make -C)
install(DIRECTORY firmware
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
  PATTERN "build" EXCLUDE)

# catkin_make run_tests: every rostest, the pytest tiers (unit, toolchain, sim, integration; JUnit XML into the test results
# directory, as rostest writes it) and roslaunch-check of every launch file; catkin_test_results
# reports them.
if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch)
  file(GLOB _rostests RELATIVE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/test/rostest/*.test)
  list(SORT _rostests)
  foreach(_test ${_rostests})
    add_rostest(${_test})
  endforeach()
  foreach(_tier unit toolchain sim integration)
    set(_xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-${_tier}.xml)
    catkin_run_tests_target(pytest ${_tier} pytest-${_tier}.xml
      COMMAND "${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --junit-xml=${_xml} test/${_tier}"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
endif()
