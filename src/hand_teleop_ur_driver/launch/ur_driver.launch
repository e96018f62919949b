<launch>
  <!-- UR driver: /joint_speed -> speedj on the realtime port; realtime state -> /joint_states. -->
  <arg name="robot_ip" default="127.0.0.1" doc="UR controller or ur5_sim host"/>
  <arg name="required" default="true" doc="false: the graph keeps running when this node dies (kill tests)"/>
  <arg name="config" default="$(find hand_teleop_ur_driver)/config/ur_driver.yaml"/>
  <node pkg="hand_teleop_ur_driver" type="ur_driver_node.py" name="ur_driver" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="robot_ip" value="$(arg robot_ip)"/>
  </node>
</launch>
