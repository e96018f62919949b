# ur_driver (nodes/ur_driver_node.py) parameters, loaded into the node's private namespace.
# Controller software claimed/expected: CB3 3.4 (1060-byte realtime packets; 3.5+ packets are
# also accepted). Units in the comments; the node refuses to start on a bad value.
robot_ip: 127.0.0.1          # UR controller or ur5_sim host (real cells often use 192.168.1.x)
realtime_port: 30003         # realtime interface: 125 Hz state in, URScript speedj/stopj out
primary_port: 30001          # primary interface, read once at start to log the software version
check_version: true          # read the version message at start (a failure only warns)
command_rate: 125.0          # Hz, speedj re-send rate while /joint_speed is fresh (new messages go out at once)
speedj_time: 0.02            # s, speedj t: with no newer command the arm brakes after t (2.5 periods at 125 Hz,
                             #    so one late command does not stutter, yet a dead driver stops the arm fast)
command_timeout: 0.02        # s, a /joint_speed older than this is not repeated; one stopj is sent instead:
                             #    2.5 periods of the regulator's 125 Hz output, so a dead regulator is noticed
                             #    20 ms after its last message (stop bound 50 ms, docs/STOP_CHAIN.md)
default_acceleration: 10.0   # rad/s^2, speedj a when points[0].accelerations is empty
                             #    (ur_modern_driver uses 100, effectively unlimited; reference §6.5)
max_acceleration: 40.0       # rad/s^2, upper clamp of speedj a (URCL's own speedj loop uses 40)
max_joint_speed: 3.14159     # rad/s, UR5 joint speed limit (180 deg/s); faster vectors are scaled down uniformly
stop_acceleration: 40.0      # rad/s^2, stopj a when input goes stale and at shutdown: controller-side emergency
                             #    braking (URCL's speedj a; its stopj(4.0) takes 125 ms from 0.5 rad/s, over the
                             #    50 ms stop bound of docs/STOP_CHAIN.md)
connect_timeout: 1.0         # s, TCP connect timeout
data_timeout: 0.5            # s, no realtime packet for this long -> close and reconnect
reconnect_min: 0.1           # s, first reconnect delay (doubles each failure)
reconnect_max: 2.0           # s, longest reconnect delay
joint_prefix: ""             # prefix of the joint names in /joint_states (e.g. "ur5_")
base_frame: base             # frame_id of ~tool_pose: ROS-I `base` = controller Base (base_link rotated pi about z)
