<launch>
  <!-- The bringup under test with required:=false: a kill -9 of a driver, the regulator or a control
       node must not make roslaunch tear the graph (simulator included) down, or nothing could be
       measured. The shipped timeouts and stop accelerations (docs/STOP_CHAIN.md). -->
  <arg name="scene" default="$(find hand_teleop_description)/config/scene.yaml"/>
  <include file="$(dirname)/bringup_under_test.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="required" value="false"/>
  </include>
</launch>
