# Status of gesture_mode_node on ~status at 5 Hz (a project message, not one of the paper's).
Header header                # stamp: ROS time of publication
string mode                  # the mode the gestures selected last ("" none yet)
string gesture               # the gesture of the newest frame, before the hold time ("" none)
string last_reject           # why the newest hand frame could not be classified ("" it could)
