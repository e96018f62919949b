# session_replay_node parameters (private namespace, loaded by launch/session_replay.launch).
# Console-controlled playback of hand-session bags (play / pause / seek / rate / stop).
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
session_dirs: ["sessions"]   # [path] folders whose *.bag files the console may load, by file name (relative: to the hand_teleop_sessions package)
state_rate: 5.0   # [Hz] rate of /teleop/replay/state
seek_gap: 0.75   # [s] silence before the first frame after a seek / load / restart; > the arm nodes' filter_reset_after (0.5 s) so the hand re-anchors
rate: 1.0   # [unitless] initial playback rate factor (0.1 .. 4)
