#!/usr/bin/env python3
"""rostest of manipulating_node wiring: silent in reaching mode; in manipulating/grasping mode the
tool0 position follows the palm and its orientation follows the hand's change of orientation
(T = H_k H_{k-1}^-1) in base_link, with an open hand; hand lost -> decelerate to rest."""

import math
import time
import unittest

import numpy as np
import rospy
import rostest

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_msgs.msg import ArmStatus
from hand_teleop_testing.teleop_test_utils import (
    FakeArm,
    Recorder,
    all_zero,
    events_of,
    hand_publisher,
    human,
    left_hand,
    mode_publisher,
    rotvec_between,
    set_mode,
    status_of,
    stream,
    wait_connected,
)


def hand(x=0.0, yaw=0.0, grab=0.0):
    """Left hand at Unity (x, 0.2, 0), palm down, fingers turned by `yaw` about Unity +y (up):
    direction (sin yaw, 0, cos yaw) -> base_link (cos yaw, -sin yaw, 0), a rotation about base -z."""
    return left_hand(grab=grab, x=x, normal=(0.0, -1.0, 0.0), direction=(math.sin(yaw), 0.0, math.cos(yaw)))


class ManipulatingNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('manipulating_node_test')
        cls.arm = FakeArm()
        cls.hand_pub = hand_publisher()
        cls.mode_pub = mode_publisher()
        cls.status = Recorder('/manipulating_node/status', ArmStatus)
        wait_connected('manipulating_node', cls.hand_pub, cls.arm.sub, cls.mode_pub)

    def test_sequence(self):
        arm = self.arm
        set_mode(self.mode_pub, REACHING, 0.1)
        t0 = time.monotonic()
        stream(self.hand_pub, 0.5, lambda el: hand(x=0.1 * el, grab=1.0))
        time.sleep(0.2)
        self.assertEqual(arm.since(t0), [], 'manipulating_node commanded in reaching mode')

        set_mode(self.mode_pub, MANIP, 0.1)
        stream(self.hand_pub, 0.3, lambda el: hand())
        B0 = arm.tool()
        # 0.3 rad yaw and 4 cm to the operator's right (Unity +x = base_link -y) over 0.8 s, open hand.
        stream(self.hand_pub, 0.8, lambda el: hand(x=0.05 * el, yaw=0.375 * el))
        stream(self.hand_pub, 0.6, lambda el: hand(x=0.04, yaw=0.3))
        B1 = arm.tool()
        rv = rotvec_between(B0[:3, :3], B1[:3, :3])
        np.testing.assert_allclose(rv, [0.0, 0.0, -0.3], atol=0.06)
        dp = B1[:3, 3] - B0[:3, 3]
        np.testing.assert_allclose(dp, [0.0, -0.04, 0.0], atol=0.01)

        # Hand lost while rotating: decelerate to rest, ~status says hand_lost.
        stream(self.hand_pub, 0.2, lambda el: hand(x=0.04, yaw=0.3 + 1.0 * el))
        t1 = time.monotonic()
        stream(self.hand_pub, 0.8, lambda el: human(left=None))
        cmds = arm.since(t1)
        self.assertTrue(cmds and np.all(cmds[-1][1] == 0.0))
        speeds = [float(np.max(np.abs(c[1]))) for c in cmds]
        self.assertEqual(speeds, sorted(speeds, reverse=True), 'deceleration must be monotone')
        st = status_of(self.status, t1 + 0.2)
        self.assertTrue(st and st[-1].hand_present is False and 'hand_lost' in events_of(st[-1]))

        # Degenerate input (NaN palm normal, zero direction): rejected with a reason, arm stays at rest,
        # node keeps running and follows again once the input is sane.
        stream(self.hand_pub, 0.3, lambda el: hand(x=0.04, yaw=0.3))
        t2 = time.monotonic()
        bad = [
            left_hand(grab=0.0, normal=(float('nan'), -1.0, 0.0)),
            left_hand(grab=0.0, direction=(0.0, 0.0, 0.0)),
            left_hand(grab=0.0, x=float('inf')),
        ]
        stream(self.hand_pub, 0.6, lambda el: bad[int(el * 100) % 3])
        cmds = arm.since(t2 + 0.1)
        self.assertTrue(cmds and all(np.all(np.isfinite(c[1])) for c in cmds))
        self.assertTrue(all_zero(cmds))
        st = status_of(self.status, t2 + 0.2)
        self.assertTrue(st and 'invalid_hand' in events_of(st[-1]) and st[-1].last_reject, st[-1:])
        p2 = arm.tool()[:3, 3]
        stream(self.hand_pub, 0.3, lambda el: hand(x=0.0))
        stream(self.hand_pub, 0.5, lambda el: hand(x=0.06 * el))
        stream(self.hand_pub, 0.5, lambda el: hand(x=0.03))
        self.assertAlmostEqual(arm.tool()[1, 3] - p2[1], -0.03, delta=0.01)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'manipulating_node', ManipulatingNodeTest)
