#!/usr/bin/env python3
"""rostest of gesture_mode_node: right-hand thumbs-up held -> /system_mode "reaching", open hand
held -> "manipulating/grasping", a fist or a half-open hand -> no change, a brief gesture -> no change."""

import math
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String

from hand_teleop_testing.teleop_test_utils import Recorder, hand_publisher, human, stream, wait_connected, wait_for


def right(grab, roll_deg, pinch=0.0):
    r = math.radians(roll_deg)  # 0: palm down, 90: palm facing left (thumb up)
    return human(
        left=dict(pos=(0.0, 0.2, 0.0), grab=1.0),
        right=dict(
            pos=(0.2, 0.2, 0.0),
            grab=grab,
            pinch=pinch,
            normal=(-math.sin(r), -math.cos(r), 0.0),
            direction=(0.0, 0.0, 1.0),
        ),
    )


class GestureModeNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('gesture_mode_node_test')
        cls.modes = Recorder('/system_mode', String)
        cls.hand_pub = hand_publisher()
        wait_connected('gesture_mode_node', cls.hand_pub, cls.modes.sub, settle=0.3)

    def data(self, t0):
        return [m.data for m in self.modes.since(t0)]

    def test_sequence(self):
        t0 = time.monotonic()
        stream(self.hand_pub, 1.0, lambda el: right(1.0, 0.0))  # fist, palm down
        stream(self.hand_pub, 1.0, lambda el: right(0.5, 90.0))  # half-open, thumb side up
        stream(self.hand_pub, 0.15, lambda el: right(0.95, 90.0))  # thumbs-up too briefly
        stream(self.hand_pub, 0.3, lambda el: right(0.5, 0.0))
        self.assertEqual(self.data(t0), [])
        stream(self.hand_pub, 0.8, lambda el: right(0.95, 90.0))  # thumbs-up held
        self.assertTrue(wait_for(lambda: self.data(t0) == ['reaching'], 1.0), self.data(t0))
        stream(self.hand_pub, 0.8, lambda el: right(0.0, 0.0))  # open hand held
        self.assertTrue(wait_for(lambda: self.data(t0) == ['reaching', 'manipulating/grasping'], 1.0), self.data(t0))
        stream(self.hand_pub, 1.0, lambda el: right(1.0, 0.0))  # fist: no change
        stream(self.hand_pub, 0.5, lambda el: human(left=None, right=None))
        time.sleep(0.2)
        self.assertEqual(self.data(t0), ['reaching', 'manipulating/grasping'])


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'gesture_mode_node', GestureModeNodeTest)
