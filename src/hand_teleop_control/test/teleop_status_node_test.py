#!/usr/bin/env python3
"""rostest of teleop_status_node: /teleop/status at >= 10 Hz with the mode, the arm nodes' status
(hand, clutch, input age, software stop, latency, event totals), the gripper status (activated,
positions, object detected, contact edges) and arm rest from /joint_states; a contact edge is
published at once, not at the next period; bad input does not kill it."""

import statistics
import threading
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState

from hand_teleop_common.vocabulary import REACHING
from hand_teleop_msgs.msg import ArmStatus, EventCount, GraspStatus, SModel_robot_input, TeleopStatus
from hand_teleop_testing.teleop_test_utils import Recorder, mode_publisher, set_mode, wait_connected, wait_for

GRIP = dict(gACT=1, gIMC=3, gGTO=1, gSTA=0, gPOA=10, gPOB=11, gPOC=12)


def counts(events):
    return [EventCount(name=k, count=n) for k, n in events.items()]


LATENCY = {'n': 50, 'p50': 1.25, 'p99': 3.5, 'max': 4.0}


def arm_status(law, events=None, latency_ms=LATENCY, **kw):
    d = dict(
        law=law,
        mode=law,
        software_stop=False,
        active=True,
        hand_present=True,
        clutch_engaged=True,
        input_age=0.01,
        latency_p50_ms=-1.0,
        latency_p99_ms=-1.0,
        latency_max_ms=-1.0,
    )
    if latency_ms:
        d.update(
            latency_n=latency_ms['n'],
            latency_p50_ms=latency_ms['p50'],
            latency_p99_ms=latency_ms['p99'],
            latency_max_ms=latency_ms['max'],
        )
    d.update(kw)
    return ArmStatus(events=counts(events or {}), **d)


class Streamer:
    """Publishes the reaching/manipulating status at 10 Hz and joint_states at 125 Hz from fields
    the test changes."""

    def __init__(self):
        self.reach = rospy.Publisher('/reaching_node/status', ArmStatus, queue_size=5)
        self.manip = rospy.Publisher('/manipulating_node/status', ArmStatus, queue_size=5)
        self.js = rospy.Publisher('/joint_states', JointState, queue_size=5)
        self.reach_kw = {}
        self.speed = 0.0
        self.on = True
        threading.Thread(target=self._status, daemon=True).start()
        threading.Thread(target=self._joints, daemon=True).start()

    def _status(self):
        while not rospy.is_shutdown():
            if self.on:
                self.reach.publish(arm_status('reaching', **self.reach_kw))
                self.manip.publish(
                    arm_status(
                        'manipulating/grasping',
                        active=False,
                        clutch_engaged=True,
                        latency_ms=None,
                        **{k: v for k, v in self.reach_kw.items() if k == 'software_stop'},
                    )
                )
            time.sleep(0.1)

    def _joints(self):
        while not rospy.is_shutdown():
            js = JointState(name=['j%d' % i for i in range(6)], position=[0.0] * 6, velocity=[self.speed] + [0.0] * 5)
            js.header.stamp = rospy.Time.now()
            self.js.publish(js)
            time.sleep(0.008)


class TeleopStatusNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('teleop_status_node_test')
        cls.status = Recorder('/teleop/status', TeleopStatus)
        cls.mode_pub = mode_publisher()
        cls.grip_pub = rospy.Publisher('/SModelRobotInput', SModel_robot_input, queue_size=5, tcp_nodelay=True)
        cls.grasp_pub = rospy.Publisher('/grasping_node/status', GraspStatus, queue_size=5)
        cls.s = Streamer()
        wait_connected('teleop_status_node', cls.grip_pub, cls.mode_pub, cls.s.js, ready=lambda: cls.status.since(0.0))

    def last(self):
        return self.status.since(0.0)[-1]

    def gripper(self, **kw):
        self.grip_pub.publish(SModel_robot_input(**dict(GRIP, **kw)))

    def test_sequence(self):
        # Rate >= 10 Hz (judged over 3 s: a VM stall may delay single messages).
        t0 = time.monotonic()
        time.sleep(3.0)
        self.assertGreaterEqual(len(self.status.since(t0)), 27)

        set_mode(self.mode_pub, REACHING)
        self.assertTrue(wait_for(lambda: self.last().mode == REACHING, 2.0))
        m = self.last()
        self.assertTrue(m.hand_present and m.clutch_engaged and not m.software_stop)
        self.assertTrue(0.0 <= m.input_age < 0.5, m.input_age)
        self.assertEqual((m.latency_p50_ms, m.latency_p99_ms), (1.25, 3.5))

        # Events: a 0.5 s velocity-limit episode counts once; names appear in recent_events.
        self.s.reach_kw = {'events': {'velocity_limit': 20, 'singularity': 2}}
        time.sleep(0.5)
        self.s.reach_kw = {}
        self.assertTrue(wait_for(lambda: self.last().limit_events == 1 and self.last().singularity_events == 1, 2.0))
        self.grasp_pub.publish(GraspStatus(events=counts({'gripper_command_ignored': 1})))
        self.assertTrue(wait_for(lambda: 'gripper_command_ignored' in self.last().recent_events, 2.0))
        time.sleep(1.0)
        self.assertEqual(self.last().recent_events, [])
        self.assertEqual(self.last().limit_events, 1)

        # Software stop as the arm nodes report it; the arm at rest from the joint speeds.
        self.s.speed = 0.3
        time.sleep(0.3)
        self.assertFalse(self.last().arm_at_rest)
        self.s.reach_kw = {'software_stop': True}
        self.assertTrue(wait_for(lambda: self.last().software_stop and not self.last().clutch_engaged, 2.0))
        self.s.speed = 0.0
        self.assertTrue(wait_for(lambda: self.last().arm_at_rest, 2.0))
        self.s.reach_kw = {}
        self.assertTrue(wait_for(lambda: not self.last().software_stop, 2.0))

        # Gripper: activated, positions; contact edges counted once each, published at once.
        self.gripper()
        self.assertTrue(wait_for(lambda: self.last().gripper_activated, 2.0))
        self.assertEqual(list(bytearray(self.last().gripper_position)), [10, 11, 12])
        delays = []
        for i in range(10):
            time.sleep(0.23)
            t_pub = rospy.Time.now()
            self.gripper(gSTA=2, gDTA=2, gDTB=2, gDTC=2, gPOA=120)
            self.assertTrue(wait_for(lambda: self.last().object_detected, 2.0))
            first = next(m for m in self.status.since(0.0) if m.object_detected and m.header.stamp >= t_pub)
            delays.append((first.header.stamp - t_pub).to_sec())
            self.assertEqual(first.grasp_contacts, i + 1)
            time.sleep(0.23)
            self.gripper(gSTA=3, gDTA=3, gDTB=3, gDTC=3)
            self.assertTrue(wait_for(lambda: not self.last().object_detected, 2.0))
        # Periodic publication alone would give a median delay of ~50 ms at 10 Hz.
        self.assertLess(statistics.median(delays), 0.03, 'contact not published at once: %s' % delays)
        self.gripper(gIMC=1)
        self.assertTrue(wait_for(lambda: not self.last().gripper_activated, 2.0))

        # Bad input is ignored; node statuses that stop are ignored after node_timeout.
        nan = float('nan')
        self.s.reach.publish(
            arm_status('reaching', input_age=nan, latency_ms={'n': 5, 'p50': nan, 'p99': nan, 'max': nan})
        )
        self.s.on = False
        self.assertTrue(wait_for(lambda: not self.last().hand_present and self.last().input_age == -1.0, 3.0))
        self.assertEqual(self.last().latency_p50_ms, 1.25)  # the last measurement is kept


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'teleop_status_aggregation', TeleopStatusNodeTest)
