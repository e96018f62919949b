<?xml version="1.0"?>
<package format="3">
  <name>publishing_regulator</name>
  <version>0.1.0</version>
  <description>Publishing regulator of the paper (Jang et al., TAROS 2019): forwards /joint_speed_temp to
    /joint_speed at once and repeats the last command every 8 ms when nothing new arrives, so the UR driver
    is fed at 125 Hz; adds an input-age gate that switches to zero velocities once the input is stale.
    The timing policy lives in a ROS-free library tested with gtest.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>trajectory_msgs</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>clang-format</test_depend>   <!-- run_tests.sh static checks (.clang-format) -->
</package>
