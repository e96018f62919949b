<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_sessions</name>
  <version>0.1.0</version>
  <description>Hand sessions as rosbags: the pick-and-place planner and signal synthesis, verification against the control laws, bag I/O, the session replay node, run analysis and the run report.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>           <!-- play_session.py runs `rosbag play` -->
  <exec_depend>std_msgs</exec_depend>
  <!-- the md5 gate imports the genpy class of each bag topic type by name (session_bag._genpy_class) -->
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_kinematics</exec_depend>
  <exec_depend>hand_teleop_control</exec_depend>
  <exec_depend>hand_teleop_description</exec_depend>   <!-- config/scene.yaml, read by the planner scripts -->
  <exec_depend>ur5_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>hand_teleop_testing</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <test_depend>roslaunch</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
