<launch>
  <!-- The simulated cell: ur5_sim (UR controller on TCP 30001-30003, Robotiq 3F on Modbus TCP,
       cameras, /sim ground truth) and a robot_state_publisher for RViz. -->
  <arg name="scene" default="$(find ur5_sim)/config/scene.yaml"/>
  <arg name="sim_config" default="$(find ur5_sim)/config/sim.yaml"/>
  <arg name="gripper_port" default="1502"/>   <!-- Modbus TCP port of the simulated gripper -->
  <arg name="cameras" default="true"/>
  <!-- robot_state_publisher from the simulation truth (arm + gripper joints). Set false when the
       bringup runs its own robot_state_publisher on the drivers' /joint_states. -->
  <arg name="robot_state_publisher" default="true"/>
  <arg name="rsp_joint_states" default="/sim/joint_states"/>

  <!-- Set before robot_state_publisher starts; same generator and scene as the simulator's model. -->
  <param name="robot_description" command="$(find ur5_sim)/nodes/generate_cell_urdf.py $(arg scene)"/>

  <node name="ur5_sim" pkg="ur5_sim" type="ur5_sim_node.py" output="screen" required="true">
    <rosparam command="load" file="$(arg sim_config)"/>
    <rosparam command="load" file="$(arg scene)"/>
    <param name="modbus_port" value="$(arg gripper_port)"/>
    <param name="cameras_enabled" value="$(arg cameras)"/>
    <param name="set_robot_description" value="false"/>
  </node>

  <node if="$(arg robot_state_publisher)" name="sim_robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher">
    <remap from="joint_states" to="$(arg rsp_joint_states)"/>
    <param name="publish_frequency" value="30.0"/>
  </node>
</launch>
