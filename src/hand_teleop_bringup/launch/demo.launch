<launch>
  <!-- The main job's graph: the whole system on the simulator (bringup sim:=true) plus a rosbag
       recorder of everything the analyzer needs. The session itself is played by scripts/demo.py
       (rosbag play with a progress display) once the cell is up. -->
  <arg name="record_bag" default="/tmp/hand_teleop_run.bag"/>
  <arg name="cameras" default="true"/>
  <arg name="bridge" default="true"/>

  <include file="$(dirname)/bringup.launch">
    <arg name="sim" value="true"/>
    <arg name="cameras" value="$(arg cameras)"/>
    <arg name="bridge" value="$(arg bridge)"/>
  </include>

  <node pkg="rosbag" type="record" name="run_recorder" output="log"
        args="-O $(arg record_bag) --lz4
              /leap_motion_input /system_mode /joint_states /joint_speed /joint_speed_temp
              /SModelRobotOutput /SModelRobotInput /sim/canister_pose /sim/tcp_pose /sim/joint_states
              /sim/place_target /sim/time /sim/controller_stop /reaching_node/status /manipulating_node/status /grasping_node/status
              /gesture_mode_node/status
              /camera1/image/compressed /camera2/image/compressed /camera3/image/compressed"/>
</launch>
