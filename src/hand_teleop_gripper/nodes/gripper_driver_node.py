#!/usr/bin/env python3
"""Robotiq gripper driver node: /SModelRobotOutput -> Modbus writes, status -> /SModelRobotInput.
See hand_teleop_gripper.gripper_node."""

from hand_teleop_gripper.gripper_node import main

if __name__ == '__main__':
    main()
