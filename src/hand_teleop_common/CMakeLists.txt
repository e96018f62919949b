cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_common)

find_package(catkin REQUIRED)
catkin_python_setup()
# hand_teleop_add_pytest() for the other packages' CMakeLists (cmake/hand_teleop_pytest.cmake).
catkin_package(CFG_EXTRAS hand_teleop_pytest.cmake)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Node-level integration tests: every test/*.test file is a rostest.
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
