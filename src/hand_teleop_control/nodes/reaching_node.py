#!/usr/bin/env python3
"""Reaching control (the paper's Algorithm 1): while /system_mode is "reaching" and the fist is
closed (grab_strength >= c1), the UR5 tool0 position follows the palm displacement with the
orientation held; publishes /joint_speed_temp. See hand_teleop_control.arm_node."""

from hand_teleop_common.vocabulary import REACHING
from hand_teleop_control.arm_node import main

if __name__ == '__main__':
    main(REACHING, 'reaching_node')
