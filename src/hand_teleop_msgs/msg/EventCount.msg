# How many times a node saw one event (a name of hand_teleop_control's vocabulary, e.g.
# "velocity_limit", "stale_hand", "gripper_command_ignored") in a period its status message names.
string name
uint32 count
