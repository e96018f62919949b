<launch>
  <!-- Bring-up of the teleoperation system.
       sim:=true  : ur5_sim plays the UR controller (TCP 30001-30003) and the gripper (Modbus TCP) on localhost.
       sim:=false : the drivers connect to the real UR5 (robot_ip) and Robotiq 3F (gripper_ip).
       Nothing else changes between the two: robot_description and robot_state_publisher (TF from
       the drivers' /joint_states) come from hand_teleop_description's description.launch either way, which starts
       no simulator node. -->
  <arg name="sim" default="true"/>
  <arg name="robot_ip" default="127.0.0.1"/>
  <arg name="gripper_ip" default="127.0.0.1"/>
  <arg name="gripper_port" default="$(eval 1502 if arg('sim') else 502)"/>  <!-- sim serves 1502: no root port needed -->
  <arg name="bridge" default="true"/>        <!-- rosbridge endpoint for Unity/ROS# on ws://:9090 -->
  <arg name="bridge_port" default="9090"/>
  <arg name="control" default="true"/>       <!-- the three control nodes (Algorithms 1-3) -->
  <!-- ROS-side gesture classifier publishing /system_mode, for set-ups without Unity's mode panel.
       Off by default: with Unity (or a recorded Unity session) /system_mode comes from there. -->
  <arg name="gesture_modes" default="false"/>
  <arg name="cameras" default="true"/>
  <!-- Browser operator console (hand_teleop_console) on http://127.0.0.1:console_port, talking to the
       bridge on bridge_port, plus the session replay node its replay panel drives. -->
  <arg name="console" default="false"/>
  <arg name="console_port" default="8080"/>
  <!-- false: nodes may die without tearing the graph down (fault-injection tests) -->
  <arg name="required" default="true"/>
  <arg name="scene" default="$(find hand_teleop_description)/config/scene.yaml"/>
  <arg name="regulator_config" default="$(find publishing_regulator)/config/regulator.yaml"/>
  <!-- true: robot_description is the exact URDF pybullet loads (adds its <contact> friction and
       placeholder masses; same frames and geometry) -->
  <arg name="simulator_parts" default="false"/>

  <include file="$(find hand_teleop_description)/launch/description.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="simulator_parts" value="$(arg simulator_parts)"/>
  </include>

  <include if="$(arg sim)" file="$(find ur5_sim)/launch/sim.launch">
    <arg name="scene" value="$(arg scene)"/>
    <arg name="gripper_port" value="$(arg gripper_port)"/>
    <arg name="cameras" value="$(arg cameras)"/>
  </include>

  <include file="$(find hand_teleop_bringup)/launch/drivers.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="gripper_ip" value="$(arg gripper_ip)"/>
    <arg name="gripper_port" value="$(arg gripper_port)"/>
    <arg name="required" value="$(arg required)"/>
  </include>

  <include file="$(find publishing_regulator)/launch/regulator.launch">
    <arg name="config" value="$(arg regulator_config)"/>
    <arg name="required" value="$(arg required)"/>
  </include>

  <include if="$(arg control)" file="$(find hand_teleop_control)/launch/control.launch">
    <arg name="gesture_modes" value="$(arg gesture_modes)"/>
    <arg name="required" value="$(arg required)"/>
  </include>

  <include if="$(arg bridge)" file="$(find hand_teleop_bridge)/launch/bridge.launch">
    <arg name="port" value="$(arg bridge_port)"/>
  </include>

  <include if="$(arg console)" file="$(find hand_teleop_console)/launch/console.launch">
    <arg name="port" value="$(arg console_port)"/>
    <arg name="bridge_url" value="ws://127.0.0.1:$(arg bridge_port)"/>
  </include>
  <include if="$(arg console)" file="$(find hand_teleop_sessions)/launch/session_replay.launch"/>
</launch>
