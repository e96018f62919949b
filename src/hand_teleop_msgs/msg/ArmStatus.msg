# Status of an arm control node (reaching_node, manipulating_node) on ~status, at status_rate and at
# once when the software stop changes (a project message, not one of the paper's).
Header header                # stamp: ROS time of publication
string law                   # the node's control law: "reaching" or "manipulating/grasping"
string mode                  # last /system_mode the node received ("" before any)
bool software_stop           # /teleop/software_stop engaged (latched until a false arrives)
bool active                  # the law commands the arm (its mode is on, or it ramps to rest)
bool stopping                # ramping to rest (mode left, stale input or software stop)
bool hand_present            # the configured hand is in the newest frame
bool clutch_engaged          # the hand drives the arm (reaching: fist closed; manipulating: present)
float64 input_age            # s since the newest hand frame arrived (-1: none yet)
float64 joint_state_age      # s since the newest valid /joint_states arrived (-1: none yet)
string last_reject           # why the newest rejected hand frame was rejected ("" none)
EventCount[] events          # events in this status period (counted per control cycle), by name
EventCount[] totals          # the control law's event counters since start, by name
uint32 latency_n             # hand frames whose hand -> command latency was measured this period
float64 latency_p50_ms       # ms, their median (-1: latency_n is 0)
float64 latency_p99_ms       # ms, their 99th percentile (-1: latency_n is 0)
float64 latency_max_ms       # ms, their maximum (-1: latency_n is 0)
float64[3] latency_parts_p50_ms  # ms, median wake, compute and publish parts of it (-1: none measured)
