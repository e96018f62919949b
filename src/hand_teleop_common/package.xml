<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_common</name>
  <version>0.1.0</version>
  <description>Shared, ROS-light building blocks of the teleoperation workspace: declared and validated parameters, loading them from the ROS parameter server, the node runner, real-time scheduling, reconnect back-off and the shared vocabulary (modes, events, joint names).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>   <!-- paths.package_dir outside a source checkout -->
  <test_depend>python3-pytest</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
