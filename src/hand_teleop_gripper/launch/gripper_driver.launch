<launch>
  <!-- Robotiq 3F driver: /SModelRobotOutput -> Modbus TCP FC16; FC04 -> /SModelRobotInput. -->
  <arg name="gripper_ip" default="127.0.0.1" doc="gripper or ur5_sim host"/>
  <arg name="required" default="true" doc="false: the graph keeps running when this node dies (kill tests)"/>
  <arg name="config" default="$(find hand_teleop_gripper)/config/gripper_driver.yaml"/>
  <node pkg="hand_teleop_gripper" type="gripper_driver_node.py" name="gripper_driver" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="gripper_ip" value="$(arg gripper_ip)"/>
  </node>
</launch>
