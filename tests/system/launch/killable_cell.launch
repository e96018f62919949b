<launch>
  <!-- The bringup under test with required:=false: a kill -9 of a driver, the regulator or a control
       node must not make roslaunch tear the graph (simulator included) down, or nothing could be
       measured. Adds config/stop_timing.yaml (short stale timeouts, hard stop accelerations). -->
  <arg name="scene" default="$(find ur5_sim)/config/scene.yaml"/>
  <include file="$(dirname)/bringup_under_test.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="required" value="false"/>
    <arg name="extra_config" value="$(dirname)/../config/stop_timing.yaml"/>
  </include>
</launch>
