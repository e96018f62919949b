#!/usr/bin/env python3
"""rostest of the console gripper commands on grasping_node: activate / open / close / reset give
the documented registers; open / close are ignored (event gripper_command_ignored, nothing sent)
while the hand drives the gripper (manipulating mode, hand present) but accepted once the hand is
gone or the software stop is engaged; activate and reset are always sent; an unknown command is
reported and sends nothing."""

import time
import unittest

import rospy
import rostest
from std_msgs.msg import Bool, String

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_msgs.msg import GraspStatus, SModel_robot_output
from hand_teleop_testing.teleop_test_utils import (
    Recorder,
    events_of,
    hand_publisher,
    left_hand,
    mode_publisher,
    set_mode,
    status_of,
    stream,
    wait_connected,
    wait_for,
)

POSITION_MAX, FORCE, COMMAND_SPEED = 255, 100, 128  # config/grasping.yaml


class GripperCommandTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('gripper_command_test')
        cls.out = Recorder('/SModelRobotOutput', SModel_robot_output)
        cls.status = Recorder('/grasping_node/status', GraspStatus)
        cls.hand_pub = hand_publisher()
        cls.cmd_pub = rospy.Publisher('/teleop/gripper_command', String, queue_size=10)
        cls.stop_pub = rospy.Publisher('/teleop/software_stop', Bool, queue_size=5)
        cls.mode_pub = mode_publisher()
        wait_connected('grasping_node', cls.hand_pub, cls.cmd_pub, cls.stop_pub, cls.mode_pub, cls.out.sub, settle=0.3)

    def command(self, c, expect_message=True):
        t0 = time.monotonic()
        self.cmd_pub.publish(String(data=c))
        if expect_message:
            self.assertTrue(wait_for(lambda: self.out.since(t0), 3.0), 'nothing sent for %r' % c)
            time.sleep(0.1)
        else:
            time.sleep(0.5)
        return self.out.since(t0), t0

    def events_since(self, t0):
        ev = {}
        for s in status_of(self.status, t0):
            for k, n in events_of(s).items():
                ev[k] = ev.get(k, 0) + n
        return ev

    def test_sequence(self):
        set_mode(self.mode_pub, 'idle', 0.2)
        # Not driven by the hand: every command is sent.
        out, _ = self.command('activate')
        self.assertEqual(len(out), 1)
        self.assertEqual((out[0].rACT, out[0].rGTO, out[0].rPRA), (1, 1, 0))
        out, _ = self.command('close')
        self.assertEqual(len(out), 1)
        m = out[0]
        self.assertEqual((m.rACT, m.rGTO, m.rMOD), (1, 1, 0))
        self.assertEqual((m.rPRA, m.rPRB, m.rPRC), (POSITION_MAX,) * 3)
        self.assertEqual((m.rSPA, m.rSPB, m.rSPC), (COMMAND_SPEED,) * 3)
        self.assertEqual((m.rFRA, m.rFRB, m.rFRC), (FORCE,) * 3)
        out, _ = self.command('activate')  # keeps the position request: does not open
        self.assertEqual((out[0].rACT, out[0].rGTO, out[0].rPRA), (1, 1, POSITION_MAX))
        out, _ = self.command('open')
        self.assertEqual((out[0].rPRA, out[0].rPRB, out[0].rPRC), (0, 0, 0))
        out, _ = self.command('reset')
        self.assertEqual(len(out), 1)
        self.assertEqual(out[0].rACT, 0)
        self.assertTrue(all(getattr(out[0], f) == 0 for f in out[0].__slots__))
        out, t_bad = self.command('explode', expect_message=False)
        self.assertEqual(out, [])
        self.assertTrue(wait_for(lambda: self.events_since(t_bad).get('gripper_command_unknown'), 2.5))

        # The hand drives the gripper: open/close ignored, activate/reset sent.
        set_mode(self.mode_pub, MANIP, 0.2)
        stream(self.hand_pub, 0.3, lambda el: left_hand(grab=0.5))
        t_drive = time.monotonic()
        for c in ('close', 'open'):
            self.cmd_pub.publish(String(data=c))
            stream(self.hand_pub, 0.3, lambda el: left_hand(grab=0.5))
        out = self.out.since(t_drive)
        self.assertTrue(out, 'the hand should keep commanding the gripper')
        self.assertTrue(
            all(m.rPRA == out[0].rPRA and m.rSPA != COMMAND_SPEED for m in out),
            'a console open/close got through while the hand drives: %s' % sorted({m.rPRA for m in out}),
        )
        self.assertTrue(wait_for(lambda: self.events_since(t_drive).get('gripper_command_ignored', 0) >= 2, 2.5))
        st = status_of(self.status, t_drive)
        self.assertTrue(any(s.hand_driving for s in st))
        self.assertTrue(any(s.last_gripper_command and not s.last_gripper_command_accepted for s in st))
        t_act = time.monotonic()
        self.cmd_pub.publish(String(data='activate'))
        stream(self.hand_pub, 0.3, lambda el: left_hand(grab=0.5))
        self.assertTrue(
            wait_for(lambda: self.events_since(t_act).get('gripper_command_activate'), 2.5),
            'activate must be sent while the hand drives',
        )

        # Software stop: the hand does not drive, close is accepted.
        self.stop_pub.publish(Bool(data=True))
        time.sleep(0.2)
        t_stop = time.monotonic()
        self.cmd_pub.publish(String(data='close'))
        stream(self.hand_pub, 0.4, lambda el: left_hand(grab=0.0))
        out = self.out.since(t_stop)
        self.assertEqual(len(out), 1, 'while stopped only the console command is sent')
        self.assertEqual(out[0].rPRA, POSITION_MAX)
        self.stop_pub.publish(Bool(data=False))
        time.sleep(0.2)

        # Hand gone (no frames for > hand_timeout): open is accepted in manipulating mode.
        time.sleep(0.7)
        out, _ = self.command('open')
        self.assertEqual(len(out), 1)
        self.assertEqual(out[0].rPRA, 0)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'gripper_command', GripperCommandTest)
