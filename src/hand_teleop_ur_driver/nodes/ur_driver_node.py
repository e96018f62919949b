#!/usr/bin/env python3
"""UR driver node: /joint_speed -> speedj, realtime packets -> /joint_states. See hand_teleop_ur_driver.driver_node."""

from hand_teleop_ur_driver.driver_node import main

if __name__ == '__main__':
    main()
