#!/usr/bin/env python3
"""System test (issue 6, item 5 f/e): a mode switch in the middle of a motion causes no jump.

The reference session drives the bringup on the simulator. While the arm moves in reaching mode
(some joint faster than --trigger rad/s for 3 ground-truth samples), the test publishes
/system_mode "manipulating/grasping" (the manipulating node takes over); once the arm moves again,
it switches back to "reaching". Around each switch ([-0.1, +0.4] s) the simulator's ground truth
must show no jump: joint accelerations within a_max (+25 %, as in the limits invariant), no TCP
position step larger than the joint speed limits allow per sample, and a TCP angular speed below
--max-angular rad/s. The node that should command after each switch must report itself active
(~status, hand_teleop_msgs/ArmStatus). The limits invariant is checked over the whole run.
"""

import argparse
import os
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
from std_msgs.msg import String

from hand_teleop_msgs.msg import ArmStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import judge  # noqa: E402
import systest_ros as sr  # noqa: E402

from hand_teleop_common.vocabulary import MANIPULATING, REACHING  # noqa: E402
from hand_teleop_kinematics import so3  # noqa: E402


def angular_speeds(t, quats):
    """|omega| [rad/s] between consecutive orientation samples (quaternions x, y, z, w)."""
    return np.array(
        [so3.quaternion_angle(quats[k - 1], quats[k]) / max(t[k] - t[k - 1], 1e-6) for k in range(1, len(t))]
    )


class ModeSwitch(unittest.TestCase):
    args = None

    def _wait_motion(self, truth, mode, want_mode, player, timeout):
        run, last = 0, None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and player.running():
            stamp, speed = truth.latest_speed()
            if stamp is not None and stamp != last:
                last = stamp
                run = run + 1 if speed >= self.args.trigger else 0
                if run >= 3 and mode['value'] == want_mode:
                    return stamp, speed
            time.sleep(0.002)
        player.kill()
        self.fail(
            'no arm motion faster than %.2f rad/s in mode %r (mode now %r)'
            % (self.args.trigger, want_mode, mode['value'])
        )

    def test_switch_mid_motion(self):
        a = self.args
        tmp = tempfile.mkdtemp(prefix='hand_teleop_systest_mode_')
        mode = {'value': ''}
        status = {'/reaching_node': [], '/manipulating_node': []}
        rospy.Subscriber('/system_mode', String, lambda m: mode.__setitem__('value', m.data), queue_size=10)
        for node in status:
            rospy.Subscriber(
                node + '/status',
                ArmStatus,
                lambda m, n=node: status[n].append((rospy.get_rostime().to_sec(), m)),
                queue_size=10,
            )
        pub = rospy.Publisher('/system_mode', String, queue_size=1, latch=False)
        truth = sr.TruthLog()
        sr.wait_for_cell(truth)
        bag = sr.reference_session()
        self.assertTrue(os.path.isfile(bag), 'reference session bag missing: %s' % bag)
        player = sr.SessionPlayer(bag, log_path=os.path.join(tmp, 'rosbag_play.log'))
        switches = []
        for src, dst, node in (
            (REACHING, MANIPULATING, '/manipulating_node'),
            (MANIPULATING, REACHING, '/reaching_node'),
        ):
            self._wait_motion(truth, mode, src, player, a.timeout)
            t_sw = rospy.get_rostime().to_sec()
            pub.publish(String(dst))
            switches.append((t_sw, src, dst, node))
            time.sleep(0.5)
        player.kill()
        time.sleep(0.3)
        d = truth.arrays()
        truth.close()
        np.savez(os.path.join(tmp, 'truth.npz'), switches=np.array([s[0] for s in switches]), **d)
        qd_max, a_max = sr.arm_limits()
        # Largest TCP displacement per second the joint limits allow (UR5 reach ~0.95 m from the
        # shoulder): a bound for "no position jump", far below what a jump (a lost or doubled
        # command) produces in 8 ms.
        v_tcp_max = 1.0 * float(np.max(qd_max))
        t_sim = judge.simulated_times(d['js_t'], d['simtime_t'], d['simtime_ref'], sr.truth_period())
        for t_sw, src, dst, node in switches:
            win = (t_sw - 0.1, t_sw + 0.4)
            sel = (d['js_t'] >= win[0]) & (d['js_t'] <= win[1])
            av, peaks = judge.acceleration_violations(d['js_t'][sel], d['js_qd'][sel], a_max, 0.25, t_sim=t_sim[sel])
            tsel = (d['tcp_t'] >= win[0]) & (d['tcp_t'] <= win[1])
            tt, tp = d['tcp_t'][tsel], d['tcp_p'][tsel]
            steps = np.linalg.norm(np.diff(tp, axis=0), axis=1) / np.maximum(np.diff(tt), 1e-3)
            w = angular_speeds(tt, d['tcp_q'][tsel])
            v_sw = float(np.max(np.abs(d['js_qd'][d['js_t'] <= t_sw][-1])))
            active = [s for tm, s in status[node] if tm > t_sw + 0.05 and tm < t_sw + 0.5]
            msg = (
                '%s -> %s at %.3f (arm at %.3f rad/s): peak joint acc %s rad/s^2 (a_max %s), peak TCP '
                'speed %.3f m/s, peak TCP angular speed %.3f rad/s; truth in %s'
                % (
                    src,
                    dst,
                    t_sw,
                    v_sw,
                    [round(x, 2) for x in peaks],
                    list(a_max),
                    float(steps.max()) if len(steps) else 0.0,
                    float(w.max()) if len(w) else 0.0,
                    tmp,
                )
            )
            print(msg)
            rospy.loginfo(msg)
            self.assertGreaterEqual(v_sw, a.trigger * 0.5, 'not mid-motion at the switch: ' + msg)
            self.assertTrue(
                any(s.active for s in active),
                '%s did not report active after the switch '
                '(status %s): %s' % (node, active[-1:] if active else None, msg),
            )
            self.assertFalse(av, 'joint acceleration jump at the switch: %s; %s' % (av[:5], msg))
            self.assertTrue(len(steps) > 0 and float(steps.max()) <= v_tcp_max, 'TCP position jump: ' + msg)
            self.assertLessEqual(float(w.max()), a.max_angular, 'TCP orientation jump: ' + msg)
        sr.check_limits_invariant(self, d)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--trigger', type=float, default=0.1, help='rad/s, joint speed that counts as mid-motion')
    ap.add_argument('--max-angular', type=float, default=1.0, help='rad/s, TCP angular speed bound at a switch')
    ap.add_argument('--timeout', type=float, default=60.0, help='s to wait for motion in a mode')
    ModeSwitch.args, _ = ap.parse_known_args(rospy.myargv()[1:])
    rospy.init_node('mode_switch_test')
    import rostest

    rostest.rosrun('hand_teleop_system_tests', 'mode_switch', ModeSwitch, sys.argv)


if __name__ == '__main__':
    main()
