cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_bridge)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)
catkin_python_setup()

# rosapi-compatible types answered by the bridge (msg/TypeDef.msg, srv/*.srv).
file(GLOB MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg msg/*.msg)
file(GLOB SRV_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv srv/*.srv)
if(MSG_FILES)
  add_message_files(FILES ${MSG_FILES})
endif()
if(SRV_FILES)
  add_service_files(FILES ${SRV_FILES})
endif()
if(MSG_FILES OR SRV_FILES)
  generate_messages(DEPENDENCIES std_msgs)
endif()

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)

catkin_install_python(PROGRAMS nodes/bridge_node.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
