# gesture_mode_node parameters (private namespace, loaded by launch/control.launch).
# Gesture mode selection: thumbs-up -> reaching, open hand -> manipulating/grasping.
# Validated at start: a bad or unknown key makes the node refuse to start, naming the key.
# Frames: base_link = UR5 REP-103 base (x forward, y left, z up); Unity = Human_Orion input frame.
hand: right   # [unitless] which Human_Orion hand drives this node
unity_to_base: [0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0]   # [unitless] row-major 3x3 M, v_base_link = M v_unity; orthonormal, det -1 (Unity is left-handed). Default = ROS# Unity2Ros (x,y,z)->(z,-x,y): operator forward = base_link +x, up = +z
unit_tolerance: 0.05   # [unitless] accepted deviation of the norms of palm_normal and palm_direction from 1
orthogonality_tolerance: 0.2   # [unitless] accepted abs(palm_normal . palm_direction), i.e. cosine of their angle
hold_time: 0.3   # [s] a gesture must persist this long before the mode changes
thumbs_grab_on: 0.8   # [unitless] grab strength at which the four fingers count as curled
thumbs_grab_off: 0.6   # [unitless] grab strength below which they no longer count
thumbs_pinch_max: 0.5   # [unitless] pinch strength above which it is not a thumbs-up
thumb_up_on_angle: 25.0   # [deg] thumb-side hand axis within this of world up: on
thumb_up_off_angle: 35.0   # [deg] thumb-side hand axis beyond this: off
open_grab_on: 0.1   # [unitless] grab strength at/below which the hand counts as open
open_grab_off: 0.25   # [unitless] grab strength above which it no longer counts
open_pinch_max: 0.3   # [unitless] pinch strength above which the hand is not open
