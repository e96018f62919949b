#!/usr/bin/env python3
"""rostest of reaching_node wiring: mode gating, fist-clutched following of the palm
displacement (direction and magnitude in base_link), clutch release/re-anchor, stale hand and
stale joint_states -> ramp to zero, 'no arm mode' -> ramp down then silence, ~status (ArmStatus)."""

import time
import unittest

import numpy as np
import rospy
import rostest

from hand_teleop_common.vocabulary import MANIPULATING as MANIP
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_msgs.msg import ArmStatus
from hand_teleop_testing.teleop_test_utils import (
    STEP_MAX,
    FakeArm,
    Recorder,
    all_zero,
    events_of,
    fist,
    hand_publisher,
    mode_publisher,
    set_mode,
    speed_steps,
    status_of,
    stream,
    wait_connected,
    wait_for,
)

QD_MAX = np.array([1.0, 1.0, 1.5, 2.0, 2.0, 2.0])


class ReachingNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('reaching_node_test')
        cls.arm = FakeArm()
        cls.hand_pub = hand_publisher()
        cls.mode_pub = mode_publisher()
        cls.status = Recorder('/reaching_node/status', ArmStatus)
        wait_connected('reaching_node', cls.hand_pub, cls.arm.sub, cls.mode_pub)

    def assert_at_rest(self, t0):
        # A starved node ramps down in more wall time (its step is capped at a_max * dt per cycle).
        at_rest = wait_for(lambda: self.arm.since(t0) and np.all(np.abs(self.arm.since(t0)[-1][1]) < 1e-4), 2.0)
        cmds = self.arm.since(t0)
        self.assertTrue(cmds, 'no commands')
        self.assertTrue(at_rest, 'not at rest: %s' % cmds[-1][1])

    def test_sequence(self):
        arm = self.arm
        # 1. Other arm mode: reaching_node publishes nothing, even with a closed moving fist.
        set_mode(self.mode_pub, MANIP, 0.1)
        t0 = time.monotonic()
        stream(self.hand_pub, 0.5, lambda el: fist(0.1 * el))
        time.sleep(0.2)
        self.assertEqual(arm.since(t0), [], 'reaching_node commanded in manipulating mode')

        # 2. Reaching with a closed fist: 10 cm forward (Unity +z) -> tool0 +x by 10 cm.
        set_mode(self.mode_pub, REACHING, 0.1)
        stream(self.hand_pub, 0.3, lambda el: fist(0.0))
        p0 = arm.tool()[:3, 3]
        t1 = time.monotonic()
        stream(self.hand_pub, 1.0, lambda el: fist(0.1 * el))
        stream(self.hand_pub, 0.6, lambda el: fist(0.1))
        dp = arm.tool()[:3, 3] - p0
        cmds = arm.since(t1)
        self.assertGreater(len(cmds), 150, 'expected >= 125 Hz commands')
        self.assertAlmostEqual(dp[0], 0.10, delta=0.02)
        self.assertLess(abs(dp[1]), 0.01)
        self.assertLess(abs(dp[2]), 0.01)
        speeds = np.array([c[1] for c in cmds])
        self.assertTrue(np.all(np.isfinite(speeds)))
        self.assertTrue(np.all(np.abs(speeds) <= QD_MAX + 1e-9))
        self.assertEqual(cmds[0][4][0], 'shoulder_pan_joint')
        self.assertEqual(len(cmds[0][2]), 6)
        a_sent = max(
            rospy.get_param('/reaching_node/speedj_acceleration'), max(rospy.get_param('/reaching_node/a_max'))
        )
        self.assertEqual(cmds[0][3], [a_sent] * 6)  # max(speedj_acceleration, a_max)
        self.assert_at_rest(t1)

        # 3. Open hand (clutch released) moving: the arm stays.
        p1 = arm.tool()[:3, 3]
        stream(self.hand_pub, 0.5, lambda el: fist(0.1 + 0.1 * el, grab=0.3))
        self.assertLess(np.linalg.norm(arm.tool()[:3, 3] - p1), 1e-3)
        # 4. Re-engage 5 cm further forward: no jump; then 5 cm back -> tool0 -x 5 cm.
        t2 = time.monotonic()
        stream(self.hand_pub, 0.3, lambda el: fist(0.15))
        # A failed re-anchor would move tool0 by the 5 cm hand offset. The filters restart while the
        # clutch is open, so re-engaging anchors on the palm itself (a filter lagging the open-hand
        # motion used to deliver ~1 mm of arm motion here).
        self.assertLess(np.linalg.norm(arm.tool()[:3, 3] - p1), 0.5e-3, 'jump on re-engaging the clutch')
        stream(self.hand_pub, 0.5, lambda el: fist(0.15 - 0.1 * el))
        stream(self.hand_pub, 0.5, lambda el: fist(0.10))
        self.assertAlmostEqual(arm.tool()[0, 3] - p1[0], -0.05, delta=0.012)
        # Per command (a_max * dt), a dropped command (header.seq gap) allowing its share.
        self.assertLessEqual(speed_steps(arm.since(t2)).max(), STEP_MAX, 'acceleration jump')

        # 5. Hand frames stop while moving: stale -> decelerate to zero, commands keep coming.
        stream(self.hand_pub, 0.2, lambda el: fist(0.10 + 0.2 * el))
        t3 = time.monotonic()
        time.sleep(0.6)
        cmds = arm.since(t3)
        self.assertGreater(len(cmds), 40, 'ticks must continue while the hand is stale')
        self.assertTrue(all_zero(arm.since(t3 + 0.4)), 'stale hand must stop the arm')
        st = status_of(self.status, t3 + 0.2)
        self.assertTrue(st and st[-1].input_age > 0.1)
        self.assertIn('stale_hand', events_of(st[-1]))

        # 6. joint_states stop: a ramp to rest within a_max, with the event in ~status.
        stream(self.hand_pub, 0.3, lambda el: fist(0.14 + 0.1 * el))
        arm.publishing = False
        t4, t4_ros = time.monotonic(), rospy.get_time()
        stream(self.hand_pub, 0.7, lambda el: fist(0.17 + 0.1 * el))
        # joint_state_timeout is 0.2 s (reaching.yaml), then the ramp (< 0.15 s from these speeds at
        # a_max): from 0.45 s on every command must be zero. Judged on the node's clock (the
        # command's stamp is when its hand frame reached the node): this process may receive
        # commands late when the VM freezes.
        late = [c for c in arm.since(t4) if c[7] > t4_ros + 0.45]
        self.assertTrue(late, 'commands must continue while joint_states are stale')
        self.assertTrue(all_zero(late), 'stale joint_states must stop the arm')
        self.assertTrue(any('stale_joint_states' in events_of(s) for s in status_of(self.status, t4 + 0.2)))
        arm.publishing = True
        time.sleep(0.2)

        # 7. Mode that is no arm mode: ramp down, then silence.
        stream(self.hand_pub, 0.3, lambda el: fist(0.2 + 0.1 * el))
        set_mode(self.mode_pub, 'idle', 0.1)
        stream(self.hand_pub, 0.6, lambda el: fist(0.23 + 0.1 * el))
        t5 = time.monotonic()
        stream(self.hand_pub, 0.3, lambda el: fist(0.29 + 0.1 * el))
        self.assertEqual(arm.since(t5), [], 'commands after the mode left reaching')

        # ~status carries the documented fields.
        st = status_of(self.status, 0.0)[-1]
        for key in (
            'mode',
            'active',
            'clutch_engaged',
            'hand_present',
            'input_age',
            'joint_state_age',
            'events',
            'latency_p50_ms',
        ):
            self.assertIn(key, st.__slots__)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'reaching_node', ReachingNodeTest)
