#!/usr/bin/env python3
"""System test (issue 6, item 5 c/d/e): the arm comes to rest when its input dies mid-motion.

The reference session is played at real time into the graph on the simulator (shipped
configuration, graph and player under SCHED_FIFO as in the pick-and-place tests). Once the
simulator's ground truth shows the arm moving (some joint faster than --trigger rad/s for 3
samples in a row, the newest of them at most one truth period old), the case's fault is injected
at once (the victim's pid is looked up before the session starts, so nothing slow lies between
trigger and fault):

  --case stale            the session stops: rosbag play is killed with SIGKILL; bound counted
                          from the arrival of the last /leap_motion_input frame (item c, 100 ms)
  --case kill_control     kill -9 of the control node of the current mode (item d, 50 ms)
  --case kill_regulator   kill -9 of the publishing regulator (item d, 50 ms)
  --case kill_ur_driver   kill -9 of the UR driver (item d, 50 ms)

and the arm must be at rest (every /sim/joint_states arm speed < --rest rad/s, and staying so for
0.3 s) within --bound s of it, measured in simulated time (the simulator's /sim/time of each
ground-truth sample: judge.physics_time). The limits
invariant is checked up to the fault (after it the stop may brake harder than a_max on purpose;
docs/STOP_CHAIN.md).
"""

import argparse
import os
import signal
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
from std_msgs.msg import String

from hand_teleop_common import realtime
from hand_teleop_common.vocabulary import MANIPULATING, REACHING

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import judge  # noqa: E402
import systest_ros as sr  # noqa: E402

VICTIMS = {'kill_regulator': '/publishing_regulator', 'kill_ur_driver': '/ur_driver'}
CONTROL_NODE = {REACHING: '/reaching_node', MANIPULATING: '/manipulating_node'}


def victim_pids():
    """{node name: pid} of every node a case may kill (asked before the session starts)."""
    names = [n.lstrip('/') for n in list(VICTIMS.values()) + list(CONTROL_NODE.values())]
    pids = realtime.node_pids(rospy.get_name(), names)
    missing = set('/' + n for n in names) - set(pids)
    if missing:
        raise AssertionError('no pid for %s' % sorted(missing))
    return pids


def wait_for_motion(truth, mode, trigger, fresh, deadline, running):
    """Block until the arm moves: 3 consecutive truth samples with some joint >= trigger rad/s in an
    arm mode, the newest at most `fresh` s older than now (a sample that waited in a queue or behind
    a stalled test process does not trigger; the next fresh one may). Returns (stamp, speed) of the
    triggering sample, or None at the deadline / when the session ends."""
    run, last_stamp = 0, None
    while time.monotonic() < deadline and running():
        stamp, speed = truth.latest_speed()
        if stamp is not None and stamp != last_stamp:
            last_stamp = stamp
            run = run + 1 if speed >= trigger else 0
        if run >= 3 and mode['value'] in CONTROL_NODE and rospy.get_rostime().to_sec() - last_stamp <= fresh:
            return last_stamp, speed
        time.sleep(0.001)
    return None


class StopOnFault(unittest.TestCase):
    args = None

    def test_stop(self):
        a = self.args
        tmp = tempfile.mkdtemp(prefix='hand_teleop_systest_stop_')
        mode = {'value': ''}
        rospy.Subscriber('/system_mode', String, lambda m: mode.__setitem__('value', m.data), queue_size=5)
        truth = sr.TruthLog()
        sr.wait_for_cell(truth)
        bag = sr.reference_session()
        self.assertTrue(os.path.isfile(bag), 'reference session bag missing: %s' % bag)
        pids = victim_pids()
        sr.realtime_priority()
        realtime.set_fifo(os.getpid(), 10)  # trigger -> fault without waiting behind the graph
        player = sr.SessionPlayer(bag, log_path=os.path.join(tmp, 'rosbag_play.log'))
        player.realtime_priority()
        period = 1.0 / rospy.get_param('/ur5_sim/truth_rate')
        hit = wait_for_motion(truth, mode, a.trigger, period, time.monotonic() + a.timeout, player.running)
        if hit is None:
            player.kill()
            self.fail(
                'the arm never moved faster than %.2f rad/s during the session (mode %r)' % (a.trigger, mode['value'])
            )
        if a.case == 'stale':
            player.kill()
            time.sleep(0.05)  # last frames in flight reach the recorder
            t_fault = float(truth.arrays()['hand_t'][-1])
            what = 'last hand frame'
        else:
            victim = VICTIMS.get(a.case) or CONTROL_NODE[mode['value']]
            t_fault = rospy.get_rostime().to_sec()
            os.kill(pids[victim], signal.SIGKILL)
            what = 'kill -9 of %s (pid %d)' % (victim, pids[victim])
        time.sleep(1.5)
        if player.running():
            player.kill()
        d = truth.arrays()
        truth.close()
        np.savez(os.path.join(tmp, 'truth.npz'), t_fault=t_fault, **d)
        wall_delay, v_ref = judge.time_to_rest(d['js_t'], d['js_qd'], t_fault, threshold=a.rest, hold=0.3)
        # Judge on simulated time (/sim/time): a slow or stalled simulator stalls its controller too.
        t_phys, t_fault_phys = judge.physics_time(
            d['js_t'], t_fault, d['simtime_t'], d['simtime_ref'], sr.truth_period()
        )
        delay, _ = judge.time_to_rest(t_phys, d['js_qd'], t_fault_phys, threshold=a.rest, hold=0.3)
        near = d['js_t'] >= t_fault - 1.0  # real-time factor of the simulator around the fault
        rtf = (t_phys[near][-1] - t_phys[near][0]) / max(d['js_t'][near][-1] - d['js_t'][near][0], 1e-9)
        fmt = lambda x: 'never' if x is None else '%.1f ms' % (1e3 * x)  # noqa: E731
        msg = (
            '%s: %s at %.3f (trigger sample at %+.1f ms) with the arm at %.3f rad/s; at rest (< %.3f rad/s) '
            'after %s of simulated time (%s wall, simulator at %.2f x real time from 1 s before the fault) '
            '(bound %.0f ms); truth in %s'
            % (
                a.case,
                what,
                t_fault,
                1e3 * (hit[0] - t_fault),
                v_ref,
                a.rest,
                fmt(delay),
                fmt(wall_delay),
                rtf,
                1e3 * a.bound,
                tmp,
            )
        )
        print(msg)
        rospy.loginfo(msg)
        self.assertGreaterEqual(v_ref, a.trigger * 0.5, 'not mid-motion at the fault: ' + msg)
        self.assertIsNotNone(delay, 'arm never at rest: ' + msg)
        self.assertLessEqual(delay, a.bound, 'arm not at rest within the bound: ' + msg)
        sr.check_limits_invariant(self, d, until=t_fault)
        # The gripper stays above the table after the fault too (whole record).
        low = judge.lowest_gripper_z(d['tcp_p'], d['tcp_q'])
        self.assertGreaterEqual(float(low.min()), 0.0, 'gripper below the table top: %.4f m' % low.min())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--case', required=True, choices=['stale', 'kill_control', 'kill_regulator', 'kill_ur_driver'])
    ap.add_argument('--bound', type=float, required=True, help='s, longest allowed time to rest')
    ap.add_argument('--trigger', type=float, default=0.1, help='rad/s, joint speed that counts as mid-motion')
    ap.add_argument('--rest', type=float, default=0.01, help='rad/s, every joint below this = at rest')
    ap.add_argument('--timeout', type=float, default=60.0, help='s to wait for motion')
    StopOnFault.args, _ = ap.parse_known_args(rospy.myargv()[1:])
    rospy.init_node('stop_test')
    import rostest

    rostest.rosrun('hand_teleop_system_tests', 'stop_' + StopOnFault.args.case, StopOnFault, sys.argv)


if __name__ == '__main__':
    main()
