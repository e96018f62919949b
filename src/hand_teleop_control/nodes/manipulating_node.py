#!/usr/bin/env python3
"""Manipulating control (the paper's Algorithm 2): while /system_mode is "manipulating/grasping",
the UR5 tool0 position follows the palm displacement and its orientation follows the hand's
change of orientation T = H_k H_{k-1}^-1; publishes /joint_speed_temp. See hand_teleop_control.arm_node."""

from hand_teleop_common.vocabulary import MANIPULATING
from hand_teleop_control.arm_node import main

if __name__ == '__main__':
    main(MANIPULATING, 'manipulating_node')
