<launch>
  <!-- Browser operator console: open http://<address>:<port>/ (needs the bridge at bridge_url).
       Parameters: config/console.yaml (every key documented there). -->
  <arg name="port" default="8080"/>
  <arg name="address" default="127.0.0.1"/>
  <arg name="bridge_url" default="ws://127.0.0.1:9090"/>
  <arg name="virtual_hand" default="false"/>
  <arg name="config" default="$(find hand_teleop_console)/config/console.yaml"/>
  <node pkg="hand_teleop_console" type="console_node.py" name="hand_teleop_console" output="screen" required="false">
    <rosparam command="load" file="$(arg config)"/>
    <param name="port" value="$(arg port)"/>
    <param name="address" value="$(arg address)"/>
    <param name="bridge_url" value="$(arg bridge_url)"/>
    <param name="virtual_hand" value="$(arg virtual_hand)"/>
  </node>
</launch>
