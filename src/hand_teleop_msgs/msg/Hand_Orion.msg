# One tracked hand as the Unity/ROS# Leap Motion (Orion) publisher sends it.
# Field-for-field identical to the authors' rain_unity/Hand_orion (md5 70f41cb3af7827caf205ea4ae0ba2ae6),
# itself the leap_motion package's 2018 Hand.msg with palm_normal/palm_direction added.
# All vectors are in the frame named by header.frame_id ("Unity": Unity world frame,
# left-handed, y up, metres), NOT the robot frame; see hand_teleop_control/hand_mapping.py.
Header header

int32 lmc_hand_id           # Leap hand id
bool is_present             # true while this hand is tracked
bool valid_gestures         # unused by the original publisher
float32 time_visible        # s
float32 confidence          # 0..1
float32 roll                # rad
float32 pitch               # rad
float32 yaw                 # rad
float32 grab_strength       # 0 (open) .. 1 (fist); the original comment said "radians"
float32 pinch_strength      # 0..1
float32[] palm_velocity     # 3 values, m/s, Unity frame
geometry_msgs/Point palm_center   # palm position, Unity frame, m (inherited comment said mm)
float32 palm_width          # m
float32 sphere_radius       # m
float32[] sphere_center     # 3 values, Unity frame
float32[] wrist_position    # 3 values, Unity frame
string to_string
geometry_msgs/Vector3 palm_normal     # unit vector out of the palm, Unity frame
geometry_msgs/Vector3 palm_direction  # unit vector palm -> fingers, Unity frame
