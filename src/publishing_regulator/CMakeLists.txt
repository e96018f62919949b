cmake_minimum_required(VERSION 3.0.2)
project(publishing_regulator)

add_compile_options(-std=c++17 -Wall -Wextra)
find_package(catkin REQUIRED COMPONENTS roscpp trajectory_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES regulator_policy
  CATKIN_DEPENDS roscpp trajectory_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free timing policy (what to publish when).
add_library(regulator_policy src/regulator_policy.cpp)

add_executable(${PROJECT_NAME}_node src/publishing_regulator_node.cpp)
add_dependencies(${PROJECT_NAME}_node ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME}_node regulator_policy ${catkin_LIBRARIES})

# Benchmark probe used by bench/bench_regulator.py (records /joint_speed arrival times).
add_executable(regulator_probe bench/regulator_probe.cpp)
add_dependencies(regulator_probe ${catkin_EXPORTED_TARGETS})
target_link_libraries(regulator_probe ${catkin_LIBRARIES})

install(TARGETS ${PROJECT_NAME}_node regulator_policy regulator_probe
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  roslaunch_add_file_check(launch)
  catkin_add_gtest(test_regulator_policy test/test_regulator_policy.cpp)
  target_link_libraries(test_regulator_policy regulator_policy)
  add_rostest(test/regulator.test)
endif()
