<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_testing</name>
  <version>0.1.0</version>
  <description>Test support shared by the packages' tests: a loopback TCP server for the driver clients and the ROS fixtures of the node-level rostests (hand frames, a fake arm, recorders).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_kinematics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rostest</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
