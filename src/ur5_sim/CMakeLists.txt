cmake_minimum_required(VERSION 3.0.2)
project(ur5_sim)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS
  nodes/ur5_sim_node.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Node-level integration tests: every test/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
