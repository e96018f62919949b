cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_kinematics)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(hand_teleop_common REQUIRED)  # hand_teleop_add_pytest()
  find_package(rostest REQUIRED)
  hand_teleop_add_pytest(test/unit)
  # Node-level integration tests: every test/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
