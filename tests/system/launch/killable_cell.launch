<launch>
  <!-- The same graph as the bringup on the simulator, but every node that a kill test shoots is
       declared here with required="false": in the shipped launch files the drivers, the regulator
       and the control nodes are required, so roslaunch would tear the whole graph (simulator
       included) down on the kill and nothing could be measured. Node configs are the shipped
       YAMLs, then config/system_test.yaml and config/stop_timing.yaml on top. -->
  <arg name="scene" default="$(find ur5_sim)/config/scene.yaml"/>
  <include file="$(find ur5_sim)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="gripper_port" value="31502"/>
    <arg name="cameras" value="false"/>
    <arg name="robot_state_publisher" value="false"/>
  </include>
  <node pkg="hand_teleop_control" type="ur_driver_node.py" name="ur_driver" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/ur_driver.yaml"/>
  </node>
  <node pkg="hand_teleop_control" type="gripper_driver_node.py" name="gripper_driver" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/gripper_driver.yaml"/>
    <param name="gripper_port" value="31502"/>
  </node>
  <node pkg="publishing_regulator" type="publishing_regulator_node" name="publishing_regulator" output="screen"
        required="false">
    <rosparam command="load" file="$(find publishing_regulator)/config/regulator.yaml"/>
  </node>
  <node pkg="hand_teleop_control" type="reaching_node.py" name="reaching_node" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/reaching.yaml"/>
  </node>
  <node pkg="hand_teleop_control" type="manipulating_node.py" name="manipulating_node" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/manipulating.yaml"/>
  </node>
  <node pkg="hand_teleop_control" type="grasping_node.py" name="grasping_node" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/grasping.yaml"/>
  </node>
  <node pkg="hand_teleop_control" type="gesture_mode_node.py" name="gesture_mode_node" output="screen" required="false">
    <rosparam command="load" file="$(find hand_teleop_control)/config/gesture_mode.yaml"/>
  </node>
  <rosparam command="load" file="$(dirname)/../config/system_test.yaml"/>
  <rosparam command="load" file="$(dirname)/../config/stop_timing.yaml"/>
</launch>
