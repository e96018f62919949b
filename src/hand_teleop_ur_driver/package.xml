<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_ur_driver</name>
  <version>0.1.0</version>
  <description>Standard-library driver for the UR CB3 controller: URScript and realtime/primary interface codecs, TCP clients with reconnect, the speedj command stream, and ur_driver_node (/joint_speed in, /joint_states out).</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>hand_teleop_common</exec_depend>
  <exec_depend>hand_teleop_kinematics</exec_depend>   <!-- ur5_model.JOINT_NAMES -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>hand_teleop_testing</test_depend>
  <test_depend>hand_teleop_common</test_depend>   <!-- hand_teleop_add_pytest() (CMake) -->
  <test_depend>roslaunch</test_depend>
  <export>
    <architecture_independent/>
  </export>
</package>
