<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_kinematics</name>
  <version>0.1.0</version>
  <description>UR5 (CB3) model, the only one in the workspace: joint names, DH parameters and limits, analytic forward and inverse kinematics, the geometric Jacobian, and rotation helpers (so3). Pure numpy, no ROS.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <test_depend>rostest</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
