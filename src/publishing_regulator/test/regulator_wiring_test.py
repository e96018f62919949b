#!/usr/bin/env python3
"""rostest: the publishing_regulator node forwards /joint_speed_temp, repeats it at ~125 Hz,
switches to zero velocities once the input is stale and resumes on fresh input."""

import threading
import time
import unittest

import rospy
import rostest
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

JOINTS = ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint']


def command(v):
    msg = JointTrajectory(joint_names=JOINTS)
    msg.header.stamp = rospy.Time.now()
    msg.points.append(JointTrajectoryPoint(velocities=[v] * 6, accelerations=[2.0] * 6))
    return msg


class RegulatorWiring(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.received = []  # (monotonic arrival time, first velocity, accelerations)
        self.sub = rospy.Subscriber('/joint_speed', JointTrajectory, self.on_msg, tcp_nodelay=True)
        self.pub = rospy.Publisher('/joint_speed_temp', JointTrajectory, queue_size=10, tcp_nodelay=True)
        deadline = time.monotonic() + 10.0
        while (
            self.pub.get_num_connections() == 0 or self.sub.get_num_connections() == 0
        ) and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertGreater(self.pub.get_num_connections(), 0, 'regulator never subscribed')

    def on_msg(self, msg):
        with self.lock:
            self.received.append(
                (
                    time.monotonic(),
                    msg.points[0].velocities[0],
                    list(msg.points[0].accelerations),
                    list(msg.joint_names),
                )
            )

    def since(self, t0):
        with self.lock:
            return [r for r in self.received if r[0] >= t0]

    def test_forward_repeat_stale_resume(self):
        # Forwarding: a new value shows up at once.
        t0 = time.monotonic()
        self.pub.publish(command(0.25))
        while not any(abs(r[1] - 0.25) < 1e-12 for r in self.since(t0)) and time.monotonic() - t0 < 2.0:
            time.sleep(0.001)
        first = [r for r in self.since(t0) if abs(r[1] - 0.25) < 1e-12]
        self.assertTrue(first, 'command was not forwarded')
        self.assertLess(first[0][0] - t0, 0.05, 'forwarding took longer than 50 ms')

        # Repetition: keep feeding slower than 125 Hz (but within the shipped stale_timeout: every
        # stale_timeout / 4) for 1 s; the output must be ~125 Hz, repeating the last input.
        t1 = time.monotonic()
        feed = rospy.get_param('/publishing_regulator/stale_timeout') / 4.0
        while time.monotonic() - t1 < 1.0:
            self.pub.publish(command(0.5))
            time.sleep(feed)
        window = [r for r in self.since(t1 + 0.1) if r[0] < t1 + 1.0]
        rate = len(window) / 0.9
        self.assertGreater(rate, 90.0, 'output rate %.1f Hz, expected ~125 Hz' % rate)
        self.assertLess(rate, 200.0, 'output rate %.1f Hz, expected ~125 Hz' % rate)
        self.assertTrue(all(abs(r[1] - 0.5) < 1e-12 for r in window[-10:]), 'repeats must be the last input')

        # Stale: stop publishing; after stale_timeout (shipped YAML) only zeros, with the stop acceleration.
        t2 = time.monotonic()
        time.sleep(0.6)
        after = [r for r in self.since(t2 + 0.2)]
        self.assertGreater(len(after), 20, 'regulator must keep publishing while stale')
        self.assertTrue(all(r[1] == 0.0 for r in after), 'stale input must give zero velocities')
        self.assertEqual(after[-1][2], [rospy.get_param('/publishing_regulator/stop_acceleration')] * 6)
        self.assertEqual(after[-1][3], JOINTS)
        nonzero = [r for r in self.since(t2) if r[1] != 0.0]
        self.assertTrue(nonzero and nonzero[-1][0] - t2 < 0.3, 'zeros came too late')

        # Resume: fresh input is forwarded again.
        t3 = time.monotonic()
        self.pub.publish(command(-0.1))
        time.sleep(0.05)
        self.assertTrue(any(abs(r[1] + 0.1) < 1e-12 for r in self.since(t3)), 'did not resume')


if __name__ == '__main__':
    rospy.init_node('regulator_wiring_test')
    rostest.rosrun('publishing_regulator', 'regulator_wiring', RegulatorWiring)
