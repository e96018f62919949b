<?xml version="1.0"?>
<package format="3">
  <name>hand_teleop_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the bare-hand teleoperation system: the paper's Human_Orion/Hand_Orion hand data
    and the Robotiq 3F SModel register messages (md5-identical to the originals), plus project messages.</description>
  <maintainer email="dev@hand-teleop.invalid">hand_teleop developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
