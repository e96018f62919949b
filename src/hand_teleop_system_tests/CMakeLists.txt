cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_system_tests)

find_package(catkin REQUIRED)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # System tests: every system/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} system/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
