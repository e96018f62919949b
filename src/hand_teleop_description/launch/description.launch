<launch>
  <!-- The cell's robot model, with or without a simulator (no simulator node here):
       robot_description from the cell generator (hand_teleop_description.urdf_gen via nodes/generate_cell_urdf.py
       and the scene file) and one robot_state_publisher on the drivers' /joint_states.
       In the model: world, table (the cell's fixture the robot is bolted to: sets base_link's
       height, the operator's reference in RViz / the console), UR5, Robotiq 3F.
       Simulator-only, never in it: the canister, the place target, the camera frames (the
       simulator's /sim topics and static TF) and, unless simulator_parts:=true, pybullet's
       <contact> friction blocks and placeholder masses of frame-only links. -->
  <arg name="scene" default="$(find hand_teleop_description)/config/scene.yaml"/>
  <!-- true: the exact URDF pybullet loads (for inspecting the physics model); the frames are identical -->
  <arg name="simulator_parts" default="false"/>
  <arg name="joint_states" default="/joint_states"/>   <!-- e.g. /sim/joint_states to view the simulator on its own -->
  <arg name="robot_state_publisher" default="true"/>

  <param name="robot_description"
         command="$(find hand_teleop_description)/nodes/generate_cell_urdf.py --simulator-parts $(arg simulator_parts) $(arg scene)"/>

  <node if="$(arg robot_state_publisher)" name="robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher">
    <remap from="joint_states" to="$(arg joint_states)"/>
    <!-- Hz, largest TF rate per joint (the drivers' 125 Hz samples are thinned to every 3rd, 24 ms);
         the ROS default, enough for RViz and the console (which reads /joint_states itself). -->
    <param name="publish_frequency" value="50.0"/>
  </node>
</launch>
