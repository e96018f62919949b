<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_system_tests</name>
  <version>0.1.0</version>
  <description>System-level tests of the teleoperation workspace: rostests that bring up several nodes (up to
    the whole graph on the simulator) and pytest suites across packages. Judged by the
    simulator's ground truth.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>rostest</test_depend>
  <!-- robot model / TF tests (robot_model_test.py, unit/test_launch_model.py) -->
  <test_depend>roslaunch</test_depend>
  <test_depend>rosgraph</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>trajectory_msgs</test_depend>
  <test_depend>liburdfdom-tools</test_depend>  <!-- check_urdf: the urdfdom parser robot_state_publisher uses -->
  <exec_depend>hand_teleop_msgs</exec_depend>
  <test_depend>hand_teleop_common</test_depend>
  <test_depend>hand_teleop_kinematics</test_depend>
  <exec_depend>hand_teleop_description</exec_depend>  <!-- system/launch/killable_cell.launch -->
  <test_depend>hand_teleop_sessions</test_depend>
  <test_depend>hand_teleop_bringup</test_depend>
  <test_depend>ur5_sim</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- console_browser: headless Chromium through the console's Playwright driver -->
  <test_depend>hand_teleop_console</test_depend>
  <test_depend>chromium</test_depend>
  <test_depend>rosnode</test_depend>          <!-- finds node pids (pause/kill checks) -->
  <test_depend>python3-rospkg</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
