# Shared parameters of reaching_node and manipulating_node (private namespaces, loaded by launch/control.launch
# before each node's own reaching.yaml / manipulating.yaml, which add the law's keys and may override these).
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
# Frames: base_link = UR5 REP-103 base (x forward, y left, z up); Unity = Human_Orion input frame.
hand: left   # [unitless] which Human_Orion hand drives this node
unity_to_base: [0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0]   # [unitless] row-major 3x3 M, v_base_link = M v_unity; orthonormal, det -1 (Unity is left-handed). Default = ROS# Unity2Ros (x,y,z)->(z,-x,y): operator forward = base_link +x, up = +z
unit_tolerance: 0.05   # [unitless] accepted deviation of the norms of palm_normal and palm_direction from 1
orthogonality_tolerance: 0.2   # [unitless] accepted abs(palm_normal . palm_direction), i.e. cosine of their angle
motion_scale: 1.0   # [m/m] gripper displacement per palm displacement
filter_enabled: true   # [unitless] One-Euro filtering of palm position and hand rotation
position_min_cutoff: 2.0   # [Hz] One-Euro cutoff of the palm position at rest
position_beta: 40.0   # [Hz/(m/s)] cutoff increase per m/s of palm speed
position_d_cutoff: 1.0   # [Hz] cutoff of the palm speed estimate
rotation_min_cutoff: 2.0   # [Hz] One-Euro cutoff of the hand rotation at rest
rotation_beta: 4.0   # [Hz/(rad/s)] cutoff increase per rad/s of hand angular speed
rotation_d_cutoff: 1.0   # [Hz] cutoff of the angular speed estimate
filter_reset_after: 0.5   # [s] a longer gap between hand frames restarts the filters
rate: 125.0   # [Hz] control tick between hand frames (UR needs 125 Hz)
hand_timeout: 0.03   # [s] hand input older than this decelerates the arm to rest at a_max: 3 Leap frames at ~110 Hz, so a 1-2 frame drop-out goes unnoticed and a stopped session is noticed after 30 ms (input-stop bound 100 ms = hand_timeout + v/a_max + one cycle, docs/STOP_CHAIN.md)
hand_stop_timeout: 0.05   # [s] hand input older than this with the arm still commanded to move: zero speed at once, braked by the controller at stop_acceleration. 5.5 frames: 1-3 frame drop-outs never reach it and the soft ramp comes first; with it a dead input stops the arm within 0.05 + 0.008 + v/40 s, <= 100 ms up to 1.7 rad/s (the ramp at a_max alone: 100 ms only up to 0.19 rad/s, the pick-and-place sessions reach 0.63; docs/STOP_CHAIN.md)
stop_acceleration: 40.0   # [rad/s^2] speedj a of that zero command: controller-side braking of a dead input, as the regulator's and the UR driver's stops (URCL's speedj a)
joint_state_timeout: 0.2   # [s] /joint_states older than this -> zero joint speed (a loaded 2-core VM stalls ~0.1 s; older states are compared with the reference as it was then)
min_frame_interval: 0.004   # [s] lower bound of the frame interval over which a palm displacement is spread
max_frame_interval: 0.1   # [s] frames further apart are not differenced (re-anchor)
max_hand_step: 0.05   # [m] larger palm jump between two frames = tracking glitch, ignored (re-anchor)
qd_max: [1.0, 1.0, 1.5, 2.0, 2.0, 2.0]   # [rad/s] joint speed limits (whole vector scaled)
a_max: [3.0, 3.0, 3.0, 3.0, 3.0, 3.0]   # [rad/s^2] joint acceleration limits of the commanded joint speeds
speedj_acceleration: 3.0    # [rad/s^2] speedj `a` sent with every command: how fast the controller ramps to each new speed (the larger of this and max(a_max) is sent). = a_max: the commanded speeds change by at most a_max per second, so the arm follows them exactly and a late command is not turned into a jerk (15 gave measured accelerations of 1.44 x a_max from command-delivery jitter). A dead driver or cut link does not brake at this `a`: each speedj program ends in stopj(ur_driver stop_acceleration) (docs/STOP_CHAIN.md)
q_min: [-6.283185, -6.283185, -3.141593, -6.283185, -6.283185, -6.283185]   # [rad] joint lower limits
q_max: [6.283185, 6.283185, 3.141593, 6.283185, 6.283185, 6.283185]   # [rad] joint upper limits
q_margin: 0.1   # [rad] band inside the joint limits never commanded into
w_stop: 0.001   # [unitless] manipulability at which motion towards a singularity stops (UR5: wrist centre ~1 cm from the shoulder singularity, or abs(sin q5) ~0.02)
w_slow: 0.005   # [unitless] manipulability below which motion towards a singularity slows (~5 cm from the shoulder singularity; the pick-and-place path stays above 0.016)
workspace_min: [-0.9, -0.9, 0.02]   # [m] base_link lower corner (x, y, z) of the box the TCP point stays in; z is the table-top floor
workspace_max: [0.9, 0.9, 1.0]   # [m] base_link upper corner of the workspace box
tcp_offset: [0.0, 0.0, 0.2]   # [m] point kept in the box, in tool0 (default: gripper finger tips ~0.2 m along the flange normal)
workspace_decel: 0.5   # [m/s^2] braking deceleration towards a box wall (the step towards a wall is capped at sqrt(2 a d))
tracking_gain: 5.0   # [1/s] correction of the execution error (what the arm did not execute of the commands) per second; 0 = open loop
max_tracking_error: 0.03   # [m] the execution reference stays this close to the measured tool0 (larger errors are dropped, not stored)
max_tracking_rotation_error: 0.3   # [rad] same for the tool0 orientation
prediction_time: 0.024   # [s] lead of the predicted hand pose p + t v (hand velocity v): makes up the One-Euro lag, the frame interval and the limiter lag; 0 = no prediction (the paper's law)
prediction_cutoff: 5.0   # [Hz] low-pass cutoff of the hand velocity used for the prediction
status_rate: 10.0   # [Hz] rate of the ~status messages (hand_teleop_msgs/ArmStatus)
sched_fifo_priority: 0   # [unitless] 0 = normal scheduling; 1..99 = SCHED_FIFO priority of all node threads (lower hand->command latency on a loaded machine; needs CAP_SYS_NICE)
