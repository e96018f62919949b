#!/usr/bin/env python3
"""rostest of the software stop: on a moving arm the reaching node ramps the commanded speed to
zero within a_max, then goes silent while the hand keeps moving; the stop is latched (a repeated
mode message does not release it) until false arrives; on release the arm does not jump (the hand
re-anchors) and follows the hand again. The grasping node sends nothing while stopped (the gripper
holds, an open hand does not open it). ~status and /teleop/status report the stop."""

import time
import unittest

import numpy as np
import rospy
import rostest
from std_msgs.msg import Bool

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_msgs.msg import ArmStatus, GraspStatus, SModel_robot_output, TeleopStatus
from hand_teleop_testing.teleop_test_utils import (
    A_MAX,
    STEP_MAX,
    FakeArm,
    Recorder,
    fist,
    hand_publisher,
    mode_publisher,
    set_mode,
    status_of,
    stream,
    wait_connected,
    wait_for,
)


class SoftwareStopTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('software_stop_test')
        cls.arm = FakeArm()
        cls.hand_pub = hand_publisher()
        cls.mode_pub = mode_publisher()
        cls.stop_pub = rospy.Publisher('/teleop/software_stop', Bool, queue_size=5, tcp_nodelay=True)
        cls.status = Recorder('/reaching_node/status', ArmStatus)
        cls.grasp_status = Recorder('/grasping_node/status', GraspStatus)
        cls.teleop = Recorder('/teleop/status', TeleopStatus)
        cls.gripper = Recorder('/SModelRobotOutput', SModel_robot_output)
        wait_connected(
            'the nodes', (cls.hand_pub, 3), (cls.stop_pub, 3), (cls.arm.sub, 2), (cls.mode_pub, 4), timeout=30.0
        )

    def set_stop(self, on):
        self.stop_pub.publish(Bool(data=on))

    def node_cmds(self, t0, node='/reaching_node'):
        return [c for c in self.arm.since(t0) if c[5] == node]

    def test_stop_on_a_moving_arm(self):
        arm = self.arm
        set_mode(self.mode_pub, REACHING, 0.2)
        stream(self.hand_pub, 0.4, lambda el: fist(0.0))
        # Fist forward at 0.2 m/s; the stop is engaged 0.6 s in, the hand keeps moving for 1.4 s more.
        t_move = time.monotonic()
        t_stop = [None]

        def moving(el):
            if el >= 0.6 and t_stop[0] is None:
                t_stop[0] = time.monotonic()
                self.set_stop(True)
            return fist(0.2 * el)

        stream(self.hand_pub, 2.0, moving)
        z_hand = 0.4
        before = [c for c in self.node_cmds(t_move) if c[0] < t_stop[0]]
        self.assertTrue(before and np.max(np.abs(before[-1][1])) > 0.15, 'the arm should be moving at the stop')
        after = self.node_cmds(t_stop[0])
        self.assertTrue(after, 'no ramp-down commands after the stop')
        # A ramp, not a jump to zero: |speed| never grows, and drops no faster than a_max. Judged
        # against receive times, which a VM stall only delays (a publisher may drop a command).
        # Commands computed before the stop message reached the node may still arrive after t_stop
        # (hand-following, possibly still accelerating): the ramp starts at the peak speed.
        speeds = [np.max(np.abs(c[1])) for c in after]
        k = int(np.argmax(speeds))
        self.assertLess(after[k][0] - t_stop[0], 0.4, 'the stop took effect late')
        t_b, v_b = after[k][0], np.abs(after[k][1])
        after = after[k + 1 :]
        self.assertTrue(after, 'no ramp after the peak')
        v = np.abs(np.array([c[1] for c in after]))
        self.assertTrue(np.all(np.diff(np.vstack([v_b, v]), axis=0) <= 1e-9), '|speed| grew during the ramp')
        for c, vi in zip(after, v):
            drop = np.max(v_b - vi)
            self.assertLessEqual(
                drop,
                A_MAX * (c[0] - t_b) + 2 * STEP_MAX,
                'speed dropped %.3f rad/s in %.3f s (faster than a_max)' % (drop, c[0] - t_b),
            )
        self.assertTrue(np.all(after[-1][1] == 0.0), 'the last command must be a zero speed: %s' % after[-1][1])
        # Ramp-down at a_max: from <= qd_max (1.5 rad/s) to 0 takes <= 0.5 s; allow VM stalls.
        self.assertLess(after[-1][0] - t_stop[0], 1.2, 'ramp-down took too long')
        self.assertEqual(self.node_cmds(time.monotonic() - 0.5), [], 'commands while stopped')
        st = status_of(self.status, t_stop[0] + 0.3)
        self.assertTrue(st and all(s.software_stop for s in st), 'reaching_node ~status must report the stop')
        self.assertTrue(
            wait_for(lambda: any(m.software_stop and m.arm_at_rest for m in self.teleop.since(t_stop[0])), 3.0),
            '/teleop/status must report software_stop with the arm at rest',
        )

        # Latched: a mode message and more hand motion do not release it.
        set_mode(self.mode_pub, REACHING)
        t_latch = time.monotonic()
        stream(self.hand_pub, 0.6, lambda el: fist(z_hand + 0.1 * el))
        z_hand += 0.06
        self.assertEqual(self.node_cmds(t_latch), [], 'the stop must stay latched until false arrives')
        self.assertEqual(self.node_cmds(t_latch, '/manipulating_node'), [])

        # Release with the hand 0.3 m further than where the stop caught it: no jump (re-anchor).
        # (the hand rests first, so the One-Euro filter lag of the moving hand is not in the check)
        stream(self.hand_pub, 0.5, lambda el: fist(z_hand))
        p_rest = arm.tool()[:3, 3]
        self.set_stop(False)
        t_rel = time.monotonic()
        stream(self.hand_pub, 0.6, lambda el: fist(z_hand))
        self.assertLess(np.linalg.norm(arm.tool()[:3, 3] - p_rest), 2e-3, 'jump on release')
        rel = self.node_cmds(t_rel)
        self.assertTrue(rel, 'the reaching node must command again after the release')
        peak = max(np.max(np.abs(c[1])) for c in rel)
        self.assertLess(peak, 0.05, 'speed jump on release: %.3f rad/s' % peak)
        self.assertTrue(wait_for(lambda: any(not s.software_stop for s in status_of(self.status, t_rel)), 2.0))
        # ... and follows the hand again: 6 cm forward -> tool0 +x 6 cm.
        stream(self.hand_pub, 0.6, lambda el: fist(z_hand + 0.1 * el))
        stream(self.hand_pub, 0.6, lambda el: fist(z_hand + 0.06))
        self.assertAlmostEqual(arm.tool()[0, 3] - p_rest[0], 0.06, delta=0.015)

    def test_gripper_holds_while_stopped(self):
        set_mode(self.mode_pub, MANIP, 0.2)
        t0 = time.monotonic()
        stream(self.hand_pub, 0.5, lambda el: fist(0.0, grab=1.0))
        out = self.gripper.since(t0)
        self.assertTrue(out and out[-1].rPRA == 255, 'the fist should close the gripper')
        self.set_stop(True)
        time.sleep(0.3)
        t1 = time.monotonic()
        stream(self.hand_pub, 0.8, lambda el: fist(0.0, grab=0.0))  # open hand while stopped
        self.assertEqual(self.gripper.since(t1), [], 'the gripper must hold while stopped')
        self.assertTrue(wait_for(lambda: any(s.software_stop for s in status_of(self.grasp_status, t1)), 2.5))
        self.set_stop(False)
        time.sleep(0.3)
        t2 = time.monotonic()
        stream(self.hand_pub, 0.4, lambda el: fist(0.0, grab=0.0))
        out = self.gripper.since(t2)
        self.assertTrue(out and out[-1].rPRA == 0, 'after the release the hand drives the gripper again')
        set_mode(self.mode_pub, 'idle', 0.3)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'software_stop', SoftwareStopTest)
