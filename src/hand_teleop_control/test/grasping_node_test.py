#!/usr/bin/env python3
"""rostest of grasping_node wiring: /SModelRobotOutput only in manipulating/grasping mode, position
request follows f_P(grab) (0 below c2, 255 at a fist), speed from the grab speed within 0..255 with
the floor, rACT = rGTO = 1 and the configured force; hand lost -> no command (gripper holds)."""

import time
import unittest

import rospy
import rostest

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_msgs.msg import SModel_robot_output
from hand_teleop_testing.teleop_test_utils import (
    Recorder,
    hand_publisher,
    human,
    left_hand,
    mode_publisher,
    set_mode,
    stream,
    wait_connected,
)


class GraspingNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('grasping_node_test')
        cls.out = Recorder('/SModelRobotOutput', SModel_robot_output)
        cls.hand_pub = hand_publisher()
        cls.mode_pub = mode_publisher()
        wait_connected('grasping_node', cls.hand_pub, cls.mode_pub, cls.out.sub, settle=0.3)

    def test_sequence(self):
        set_mode(self.mode_pub, REACHING, 0.1)
        t0 = time.monotonic()
        stream(self.hand_pub, 0.4, lambda el: left_hand(grab=min(1.0, 2.5 * el)))
        time.sleep(0.1)
        self.assertEqual(self.out.since(t0), [], 'gripper commanded in reaching mode')

        set_mode(self.mode_pub, MANIP, 0.1)
        t1 = time.monotonic()
        stream(self.hand_pub, 0.3, lambda el: left_hand(grab=0.05))
        stream(self.hand_pub, 1.0, lambda el: left_hand(grab=0.05 + 0.95 * el))  # close over 1 s
        stream(self.hand_pub, 0.3, lambda el: left_hand(grab=1.0))
        msgs = self.out.since(t1)
        self.assertGreater(len(msgs), 100)
        self.assertEqual(msgs[0].rPRA, 0)
        self.assertEqual(msgs[-1].rPRA, 255)
        for m in msgs:
            self.assertEqual((m.rACT, m.rGTO, m.rMOD), (1, 1, 0))
            self.assertEqual(m.rPRA, m.rPRB)
            self.assertEqual(m.rPRA, m.rPRC)
            self.assertEqual((m.rFRA, m.rFRB, m.rFRC), (100, 100, 100))
            self.assertTrue(40 <= m.rSPA <= 255 and m.rSPA == m.rSPB == m.rSPC)
        closing = [m.rSPA for m in msgs if 0 < m.rPRA < 255]
        self.assertTrue(closing and max(closing) > 40, 'grab speed must raise rSPx above the floor')
        self.assertEqual(msgs[-1].rSPA, 40, 'still fist: speed back at the floor')
        positions = [m.rPRA for m in msgs]
        self.assertEqual(positions, sorted(positions), 'closing the hand must not open the gripper')

        # Hand lost: no command (the gripper keeps holding). Commands of the last frames may still
        # be on their way to this (possibly starved) process: let them arrive first.
        time.sleep(0.3)
        t2 = time.monotonic()
        stream(self.hand_pub, 0.4, lambda el: human(left=None))
        time.sleep(0.1)
        self.assertEqual(self.out.since(t2), [])
        # Open again: position 0.
        stream(self.hand_pub, 0.3, lambda el: left_hand(grab=0.0))
        self.assertEqual(self.out.since(t2)[-1].rPRA, 0)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'grasping_node', GraspingNodeTest)
