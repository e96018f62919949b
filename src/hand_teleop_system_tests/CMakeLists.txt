cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_system_tests)

find_package(catkin REQUIRED)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(hand_teleop_common REQUIRED)  # hand_teleop_add_pytest()
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  hand_teleop_add_pytest(unit)
  roslaunch_add_file_check(system/launch USE_TEST_DEPENDENCIES)
  # System tests: every system/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} system/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
