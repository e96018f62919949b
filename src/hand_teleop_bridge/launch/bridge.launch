<launch>
  <!-- rosbridge v2 WebSocket endpoint for the Unity/ROS# control room.
       Parameters: config/bridge.yaml (every key documented there). -->
  <arg name="port" default="9090"/>
  <arg name="address" default="0.0.0.0"/>
  <arg name="config" default="$(find hand_teleop_bridge)/config/bridge.yaml"/>
  <node pkg="hand_teleop_bridge" type="bridge_node.py" name="hand_teleop_bridge" output="screen" required="false">
    <rosparam command="load" file="$(arg config)"/>
    <param name="port" value="$(arg port)"/>
    <param name="address" value="$(arg address)"/>
  </node>
</launch>
