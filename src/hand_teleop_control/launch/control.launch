<launch>
  <!-- The paper's control core: reaching (Algorithm 1), manipulating (Algorithm 2) and grasping
       (Algorithm 3) nodes, switched by /system_mode, the teleop status aggregator (/teleop/status),
       plus the optional ROS-side gesture mode selector (for set-ups without the Unity mode panel). Each node reads its YAML from config/; the two arm nodes first load the shared config/arm.yaml. -->
  <arg name="gesture_modes" default="true" doc="start gesture_mode_node (publishes /system_mode from hand gestures)"/>
  <arg name="required" default="true" doc="false: the graph keeps running when this node dies (kill tests)"/>
  <arg name="arm_config" default="$(find hand_teleop_control)/config/arm.yaml" doc="shared by reaching_node and manipulating_node, loaded before their own file"/>
  <arg name="reaching_config" default="$(find hand_teleop_control)/config/reaching.yaml"/>
  <arg name="manipulating_config" default="$(find hand_teleop_control)/config/manipulating.yaml"/>
  <arg name="grasping_config" default="$(find hand_teleop_control)/config/grasping.yaml"/>
  <arg name="gesture_config" default="$(find hand_teleop_control)/config/gesture_mode.yaml"/>
  <arg name="teleop_status_config" default="$(find hand_teleop_control)/config/teleop_status.yaml"/>

  <node pkg="hand_teleop_control" type="reaching_node.py" name="reaching_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg arm_config)"/>
    <rosparam command="load" file="$(arg reaching_config)"/>
  </node>
  <node pkg="hand_teleop_control" type="manipulating_node.py" name="manipulating_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg arm_config)"/>
    <rosparam command="load" file="$(arg manipulating_config)"/>
  </node>
  <node pkg="hand_teleop_control" type="grasping_node.py" name="grasping_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg grasping_config)"/>
  </node>
  <!-- Always on: the console and Unity clients render the same status and grasp cue from it. -->
  <node pkg="hand_teleop_control" type="teleop_status_node.py" name="teleop_status_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg teleop_status_config)"/>
  </node>
  <node if="$(arg gesture_modes)" pkg="hand_teleop_control" type="gesture_mode_node.py" name="gesture_mode_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg gesture_config)"/>
  </node>
</launch>
