#!/usr/bin/env python3
"""rostest: launch/control.launch starts all four nodes with their YAMLs, each advertising its
outputs, and only the node of the active mode commands /joint_speed_temp."""

import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_testing.teleop_test_utils import (
    STEP_MAX,
    FakeArm,
    fist,
    hand_publisher,
    mode_publisher,
    set_mode,
    speed_steps,
    stream,
    wait_connected,
    wait_for,
)


class ControlLaunchTest(unittest.TestCase):
    def test_all_nodes_up_and_gated(self):
        rospy.init_node('control_launch_test')
        master = rosgraph.Master('/control_launch_test')

        def pubs():
            return {t: set(n) for t, n in master.getSystemState()[0]}

        want = {
            '/joint_speed_temp': {'/reaching_node', '/manipulating_node'},
            '/SModelRobotOutput': {'/grasping_node'},
            '/system_mode': {'/gesture_mode_node'},
            '/reaching_node/status': {'/reaching_node'},
            '/manipulating_node/status': {'/manipulating_node'},
        }
        self.assertTrue(wait_for(lambda: all(want[t] <= pubs().get(t, set()) for t in want), 30.0), pubs())

        arm = FakeArm()
        hand_pub = hand_publisher()
        mode_pub = mode_publisher()
        wait_connected('the arm and gesture nodes', (hand_pub, 3))
        set_mode(mode_pub, REACHING, 0.2)
        x0 = arm.tool()[0, 3]
        # Left fist moving forward (reaching follows), right hand absent (no gesture).
        stream(hand_pub, 0.3, lambda el: fist(0.0))
        stream(hand_pub, 0.6, lambda el: fist(0.1 * el))
        stream(hand_pub, 0.4, lambda el: fist(0.06))
        self.assertAlmostEqual(arm.tool()[0, 3] - x0, 0.06, delta=0.015)

        # Hand-over while moving: reaching -> manipulating/grasping with the hand still moving. The
        # manipulating node starts from the measured joint speed: no jump in the commanded speed.
        t1 = time.monotonic()
        stream(hand_pub, 0.4, lambda el: fist(0.06 + 0.1 * el))
        set_mode(mode_pub, MANIP)
        stream(hand_pub, 0.5, lambda el: fist(0.10 + 0.1 * el))
        cmds = arm.since(t1)
        speeds = np.array([c[1] for c in cmds])
        self.assertGreater(np.max(np.abs(speeds)), 0.1, 'the arm should be moving across the switch')
        # Judged per command, not per receive time: this test process's receive times bunch up when
        # the VM freezes, while each node limits its own step to a_max * dt (3 rad/s^2 * 8 ms) per
        # command (a loaded publisher may drop commands: header.seq counts them).
        for node in ('/reaching_node', '/manipulating_node'):
            mine = [c for c in cmds if c[5] == node]
            self.assertGreater(len(mine), 5, '%s did not command across the switch' % node)
            per_cmd = speed_steps(mine)
            self.assertLessEqual(per_cmd.max(), STEP_MAX, '%s speed step %.3f rad/s' % (node, per_cmd.max()))
        # Hand-over: the manipulating node starts from the measured speed, which is one of the
        # reaching node's last commands (joint_states lag one 8 ms period; a late mode message
        # can let the reaching node command a few more cycles).
        first = next(i for i, c in enumerate(cmds) if c[5] == '/manipulating_node')
        before = [c[1] for c in cmds[:first] if c[5] == '/reaching_node'][-6:]
        self.assertTrue(before, 'no reaching command before the hand-over')
        gap = min(np.max(np.abs(cmds[first][1] - v)) for v in before)
        self.assertLessEqual(gap, 2 * STEP_MAX, 'speed jump at the mode switch: %.3f rad/s' % gap)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'control_launch', ControlLaunchTest)
