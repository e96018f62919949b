<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_console</name>
  <version>0.1.0</version>
  <description>Browser operator console (the paper's virtual control room without Unity or VR): three camera
    views, a 3-D robot view from robot_description and /joint_states, status and control panels (modes,
    software stop, gripper), grasp feedback with a sound cue, a virtual-hand input and session replay
    control. Served by a small HTTP node; talks to ROS only through the hand_teleop_bridge rosbridge
    endpoint with roslibjs. Front-end packages come from npm (package-lock.json).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_bridge</exec_depend>
  <exec_depend>hand_teleop_msgs</exec_depend>
  <exec_depend>nodejs</exec_depend>        <!-- npm ci of web/ deps at bootstrap -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>rospack</test_depend>         <!-- test_install_space.py runs `rospack find` -->
  <test_depend>python3-rospkg</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <export>
    <architecture_independent/>
  </export>
</package>
