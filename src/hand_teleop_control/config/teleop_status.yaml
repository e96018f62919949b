# teleop_status_node parameters (private namespace, loaded by launch/control.launch).
# Aggregates the control nodes' status, /SModelRobotInput, /joint_states and /system_mode into
# /teleop/status (hand_teleop_msgs/TeleopStatus) for operator consoles and Unity clients.
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
status_rate: 10.0   # [Hz] rate of /teleop/status (also sent at once on mode / stop / contact changes); >= 10
rest_speed: 0.01   # [rad/s] the arm is at rest when every |joint speed| in /joint_states is below this
rest_time: 0.1   # [s] ... for at least this long
joint_state_timeout: 0.5   # [s] /joint_states older than this: arm_at_rest false
node_timeout: 1.0   # [s] a node status older than this is ignored (node gone)
recent_window: 0.5   # [s] recent_events holds the event names of the node statuses received in this window
