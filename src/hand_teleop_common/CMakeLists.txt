cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_common)

find_package(catkin REQUIRED)
catkin_python_setup()
# hand_teleop_add_pytest() for the other packages' CMakeLists (cmake/hand_teleop_pytest.cmake).
catkin_package(CFG_EXTRAS hand_teleop_pytest.cmake)

if(CATKIN_ENABLE_TESTING)
  include(cmake/hand_teleop_pytest.cmake)  # this package's own suite; the others find_package() it
  hand_teleop_add_pytest(test/unit)
endif()
