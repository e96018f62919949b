<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_control</name>
  <version>0.1.0</version>
  <description>Control core of the bare-hand teleoperation system (Jang et al., TAROS 2019): hand mapping and
    filtering, the paper's reaching/manipulating/grasping control laws (Algorithms 1-3) with the command-stream
    safety limits, gesture-based mode selection, the grasp policy, the teleop status aggregator, and their thin
    ROS nodes.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_kinematics</exec_depend>
  <exec_depend>hand_teleop_gripper</exec_depend>   <!-- the 3F register map (grasp policy, status) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>hand_teleop_testing</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <test_depend>roslaunch</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
