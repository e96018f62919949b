cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_control)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

# Every executable script in nodes/ is a ROS node.
file(GLOB NODE_SCRIPTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} nodes/*.py)
if(NODE_SCRIPTS)
  catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Node-level integration tests: every test/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
