<launch>
  <!-- Both hardware drivers; they do not know whether the far end is the real robot or ur5_sim. -->
  <arg name="robot_ip" default="127.0.0.1" doc="UR controller (or ur5_sim) host"/>
  <arg name="gripper_ip" default="127.0.0.1" doc="Robotiq 3F (or ur5_sim) host"/>
  <arg name="gripper_port" default="502" doc="Modbus TCP port of the gripper"/>
  <arg name="required" default="true" doc="false: the graph keeps running when this node dies (kill tests)"/>
  <arg name="ur_driver_config" default="$(find hand_teleop_ur_driver)/config/ur_driver.yaml"/>
  <arg name="gripper_driver_config" default="$(find hand_teleop_gripper)/config/gripper_driver.yaml"/>

  <include file="$(find hand_teleop_ur_driver)/launch/ur_driver.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="config" value="$(arg ur_driver_config)"/>
    <arg name="required" value="$(arg required)"/>
  </include>
  <include file="$(find hand_teleop_gripper)/launch/gripper_driver.launch">
    <arg name="gripper_ip" value="$(arg gripper_ip)"/>
    <arg name="config" value="$(arg gripper_driver_config)"/>
    <arg name="required" value="$(arg required)"/>
  </include>
  <!-- gripper_port overrides the YAML (the simulator serves an unprivileged port). -->
  <param name="gripper_driver/gripper_port" value="$(arg gripper_port)"/>
</launch>
