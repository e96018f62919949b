# One Leap Motion frame as the Unity/ROS# publisher sends it on /leap_motion_input.
# Field-for-field identical to the authors' rain_unity/Human_orion (md5 68d6ddc9f4bdf28d17d047e58c8d08d8).
Header header

int32 lmc_frame_id
int32 nr_of_hands
int32 nr_of_fingers
int32 nr_of_gestures
float32 current_frames_per_second   # Hz
string to_string
Hand_Orion right_hand
Hand_Orion left_hand
