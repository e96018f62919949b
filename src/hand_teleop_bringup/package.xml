<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_bringup</name>
  <version>0.1.0</version>
  <description>Launch files of the whole system: bringup.launch (sim:=true on ur5_sim, sim:=false on the real UR5 and Robotiq 3F), drivers.launch and demo.launch (the main job with a run recorder).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>hand_teleop_description</exec_depend>
  <exec_depend>hand_teleop_ur_driver</exec_depend>
  <exec_depend>hand_teleop_gripper</exec_depend>
  <exec_depend>publishing_regulator</exec_depend>
  <exec_depend>hand_teleop_control</exec_depend>
  <exec_depend>hand_teleop_bridge</exec_depend>
  <exec_depend>hand_teleop_console</exec_depend>
  <exec_depend>hand_teleop_sessions</exec_depend>
  <exec_depend>ur5_sim</exec_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
