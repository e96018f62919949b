# hand_teleop_console: HTTP server of the browser operator console (private params of console_node).
# Every key is validated at start; a bad value makes the node refuse to start, naming the key.

address: "127.0.0.1"        # interface to bind; the console can move the robot, so localhost by default
port: 8080                  # TCP port (0 = pick a free one; the bound port is written to ~actual_port)
bridge_url: "ws://127.0.0.1:9090"  # rosbridge endpoint the page connects to ("{host}" = the page's host)
virtual_hand: false         # virtual-hand input enabled at page load (always shown; false = user ticks it)
vhand_hand: "left"          # Human_Orion hand the virtual hand fills (the control nodes' `hand`)
vhand_rate: 90.0            # Hz, virtual-hand publishing rate while enabled
cameras: ["/camera1/image/compressed", "/camera2/image/compressed", "/camera3/image/compressed"]
camera_throttle: 0.05       # s, least interval between two frames of one camera sent to the page
joint_states_throttle: 0.033  # s, least interval between two /joint_states sent to the page
# Staleness (s): older data is marked stale (greyed, no green values); the connection pill is green
# only while /joint_states and /teleop/status are both fresh (bridge up and the robot side talking).
camera_timeout: 1.0         # s, per camera (15 Hz: 15 frame periods; 3 periods at the browser test's 3 Hz)
joint_states_timeout: 0.5   # s, /joint_states -> 3-D view (driver 125 Hz, page gets ~30 Hz)
status_timeout: 0.5         # s, /teleop/status -> status values and stop state (10 Hz: 5 periods)
gripper_timeout: 0.5        # s, /SModelRobotInput -> gripper state (driver 50 Hz, page gets 10 Hz)
retry_startup_delay: 2.0    # s, wait between bind attempts while the port is taken
