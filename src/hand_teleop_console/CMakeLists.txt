cmake_minimum_required(VERSION 3.0.2)
project(hand_teleop_console)
# node_modules/ (npm ci) holds executable files of the npm packages that are not ROS programs.
#catkin_lint: ignore uninstalled_script

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS nodes/console_node.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch web DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The browser files the console serves from npm (console_params.VENDOR_FILES); node_modules is made
# by `npm ci` (scripts/bootstrap.sh) before the build; test/unit/test_install_space.py checks that
# every VENDOR_FILES entry is installed and served from the install space.
install(FILES node_modules/roslib/build/roslib.min.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/roslib/build OPTIONAL)
install(FILES node_modules/three/build/three.core.js node_modules/three/build/three.module.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/three/build OPTIONAL)
install(FILES node_modules/three/examples/jsm/controls/OrbitControls.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/three/examples/jsm/controls OPTIONAL)
install(FILES node_modules/three/examples/jsm/loaders/ColladaLoader.js node_modules/three/examples/jsm/loaders/STLLoader.js
              node_modules/three/examples/jsm/loaders/TGALoader.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/three/examples/jsm/loaders OPTIONAL)
install(FILES node_modules/three/examples/jsm/loaders/collada/ColladaComposer.js
              node_modules/three/examples/jsm/loaders/collada/ColladaParser.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/three/examples/jsm/loaders/collada OPTIONAL)
install(FILES node_modules/urdf-loader/src/URDFClasses.js node_modules/urdf-loader/src/URDFLoader.js
        DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/node_modules/urdf-loader/src OPTIONAL)

if(CATKIN_ENABLE_TESTING)
  find_package(hand_teleop_common REQUIRED)  # hand_teleop_add_pytest()
  find_package(roslaunch REQUIRED)
  find_package(rostest REQUIRED)
  hand_teleop_add_pytest(test/unit)
  roslaunch_add_file_check(launch)
  file(GLOB ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
