<launch>
  <!-- Publishing regulator: /joint_speed_temp -> /joint_speed at 125 Hz with an input-age gate. -->
  <arg name="required" default="true" doc="false: the graph keeps running when this node dies (kill tests)"/>
  <arg name="config" default="$(find publishing_regulator)/config/regulator.yaml"/>
  <node pkg="publishing_regulator" type="publishing_regulator_node" name="publishing_regulator" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
