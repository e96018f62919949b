# Teleoperation status for operator consoles and Unity clients (issue 7; a project message, not
# one of the paper's). Published on /teleop/status by hand_teleop_control/teleop_status_node at
# status_rate (>= 10 Hz) and at once when mode, software_stop or object_detected changes.
Header header                # stamp: ROS time of publication
string mode                  # last /system_mode ("" before any)
bool software_stop           # stop engaged, as the arm nodes report it (any arm node reporting it)
bool arm_at_rest             # all |joint speed| in /joint_states below rest_speed (rad/s) for
                             #   rest_time (s); false while /joint_states are missing or stale
bool hand_present            # the arm nodes see the configured hand (false when their status is stale)
bool clutch_engaged          # the arm node of the current mode is driven by the hand (reaching: fist
                             #   closed; manipulating: hand present); false in other modes or stopped
float64 input_age            # s since the newest hand frame arrived at the arm nodes (-1: never)
string[] recent_events       # event names in the nodes' status messages of the last recent_window s,
                             #   sorted (arm nodes: e.g. "velocity_limit", "joint_limit", "workspace",
                             #   "singularity", "stale_hand", "stale_joint_states", "clutch_open";
                             #   grasping node: e.g. "gripper_command_ignored")
uint32 limit_events          # totals since start: episodes (onsets) of velocity/joint/workspace/
uint32 singularity_events    #   tracking limits, of the singularity slow-down, of stale hand
uint32 stale_events          #   input or joint_states
bool gripper_activated       # gACT == 1 and gIMC == 3 (activation complete)
uint8[3] gripper_position    # gPOA, gPOB, gPOC (register counts, 0 open .. 255 closed)
bool object_detected         # contact: activated and (any finger gDTA/B/C in {1, 2} or gSTA in {1, 2})
uint32 grasp_contacts        # number of rising edges of object_detected since start (the cue trigger)
float64 latency_p50_ms       # ms, hand -> command latency measured by the arm nodes in their last
float64 latency_p99_ms       #   status period with commands (-1: none yet)
