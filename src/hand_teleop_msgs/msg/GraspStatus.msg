# Status of grasping_node on ~status, at 1 Hz and at once after a console gripper command (a project
# message, not one of the paper's).
Header header                # stamp: ROS time of publication
string mode                  # last /system_mode the node received ("" before any)
bool active                  # mode "manipulating/grasping" and no software stop
bool software_stop           # /teleop/software_stop engaged (latched until a false arrives)
bool hand_driving            # the hand drives the gripper (console open/close are refused)
bool hand_commanded          # the newest hand frame gave a command (the three fields below)
uint8 last_position          # its rPRA (register counts, 0 open .. 255 closed)
uint8 last_speed             # its rSPA (register counts)
uint8 last_force             # its rFRA (register counts)
string last_gripper_command  # the newest console command ("activate", "open", ...; "" none yet)
bool last_gripper_command_accepted  # it was sent to the gripper
string last_gripper_command_reason  # why not: "unknown" or "hand_driving" ("" when accepted)
EventCount[] events          # events in this status period, by name (e.g. "commands", "hand_lost")
