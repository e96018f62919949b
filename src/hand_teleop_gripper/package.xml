<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_gripper</name>
  <version>0.1.0</version>
  <description>Standard-library driver for the Robotiq 3-finger gripper: Modbus TCP codec, the register map, a client with reconnect, and gripper_driver_node (/SModelRobotOutput in, /SModelRobotInput out).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>hand_teleop_testing</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <test_depend>roslaunch</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
