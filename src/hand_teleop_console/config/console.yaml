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
retry_startup_delay: 2.0    # s, wait between bind attempts while the port is taken
