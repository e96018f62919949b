cmake_minimum_required(VERSION 3.0.2)
project(ur5_sim)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS
  nodes/${PROJECT_NAME}_node.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(hand_teleop_common REQUIRED)  # hand_teleop_add_pytest()
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  hand_teleop_add_pytest(test/unit)
  roslaunch_add_file_check(launch)
  # Node-level integration tests: every test/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
