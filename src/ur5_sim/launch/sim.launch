<launch>
  <!-- The simulated cell, in the place of the robot: ur5_sim (UR controller on TCP 30001-30003,
       Robotiq 3F on Modbus TCP, cameras with their static TF, /sim ground truth). Like the real
       robot it sets no robot_description and publishes no arm TF: the bringup's description.launch
       does that on the drivers' /joint_states, sim or real. To look at the simulator alone:
       roslaunch hand_teleop_description description.launch joint_states:=/sim/joint_states. -->
  <arg name="scene" default="$(find hand_teleop_description)/config/scene.yaml"/>
  <arg name="sim_config" default="$(find ur5_sim)/config/sim.yaml"/>
  <arg name="gripper_port" default="1502"/>   <!-- Modbus TCP port of the simulated gripper -->
  <arg name="cameras" default="true"/>

  <node name="ur5_sim" pkg="ur5_sim" type="ur5_sim_node.py" output="screen" required="true">
    <rosparam command="load" file="$(arg sim_config)"/>
    <rosparam command="load" file="$(arg scene)"/>
    <param name="modbus_port" value="$(arg gripper_port)"/>
    <param name="cameras_enabled" value="$(arg cameras)"/>
    <param name="set_robot_description" value="false"/>
  </node>
</launch>
