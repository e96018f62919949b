<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_control</name>
  <version>0.1.0</version>
  <description>Control core of the bare-hand teleoperation system (Jang et al., TAROS 2019): UR5 analytic
    kinematics, hand mapping and filtering, the paper's reaching/manipulating/grasping control laws (Algorithms 1-3),
    gesture-based mode selection, safety limits, and stdlib-socket drivers for the UR controller and the
    Robotiq 3F gripper (Modbus TCP).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>rosbag</exec_depend>           <!-- play_session.py runs `rosbag play` -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>python3-rosbags</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <test_depend>python3-hypothesis</test_depend>
</package>
