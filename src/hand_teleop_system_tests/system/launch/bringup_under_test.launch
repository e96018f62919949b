<launch>
  <!-- The lead's bringup (src/hand_teleop_bringup/launch/bringup.launch, sim:=true) as the system tests run it: no rosbridge
       endpoint and no cameras (neither is judged, and the camera renderer costs a core of the
       2-core CI machine), config/system_test.yaml (test-only controller ports, 125 Hz ground truth)
       and optionally one more file of the same kind (extra_config, e.g. a bench's truth rate). The
       shipped node configs otherwise: no test overrides a safety or timing value
       (src/hand_teleop_system_tests/unit/test_system_test_overrides.py). -->
  <arg name="scene" default="$(find hand_teleop_description)/config/scene.yaml"/>
  <arg name="extra_config" default=""/>
  <arg name="required" default="true"/>
  <!-- The browser console test (hand_teleop_console) needs the endpoint, the cameras and the console. -->
  <arg name="bridge" default="false"/>
  <arg name="bridge_port" default="9090"/>
  <arg name="cameras" default="false"/>
  <arg name="console" default="false"/>
  <arg name="console_port" default="8080"/>
  <include file="$(find hand_teleop_bringup)/launch/bringup.launch">
    <arg name="sim" value="true"/>
    <arg name="bridge" value="$(arg bridge)"/>
    <arg name="bridge_port" value="$(arg bridge_port)"/>
    <arg name="cameras" value="$(arg cameras)"/>
    <arg name="console" value="$(arg console)"/>
    <arg name="console_port" value="$(arg console_port)"/>
    <arg name="gripper_port" value="31502"/>
    <arg name="scene" value="$(arg scene)"/>
    <arg name="required" value="$(arg required)"/>
  </include>
  <rosparam command="load" file="$(dirname)/../config/system_test.yaml"/>
  <rosparam if="$(eval arg('extra_config') != '')" command="load" file="$(arg extra_config)"/>
</launch>
