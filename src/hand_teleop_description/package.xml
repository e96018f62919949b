<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_description</name>
  <version>0.1.0</version>
  <description>The cell description shared by the simulated and the real bringup: the scene file (table, canister, place target, initial joints), the URDF generator (world, table, UR5, Robotiq 3F) and description.launch (robot_description + robot_state_publisher).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_kinematics</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
