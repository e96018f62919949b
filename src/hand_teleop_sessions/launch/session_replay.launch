<launch>
  <!-- Console-controlled session replay (issue 7): plays hand-session bags from session_dirs into
       the live system on /teleop/replay/command (JSON), reports /teleop/replay/state. -->
  <arg name="config" default="$(find hand_teleop_sessions)/config/session_replay.yaml"/>
  <node pkg="hand_teleop_sessions" type="session_replay_node.py" name="session_replay_node" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
