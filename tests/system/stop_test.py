#!/usr/bin/env python3
"""System test (issue 6, item 5 c/d/e): the arm comes to rest when its input dies mid-motion.

The reference session is played at real time into the graph on the simulator. Once the simulator's
ground truth shows the arm moving (some joint faster than --trigger rad/s for 3 samples in a row),
the case's fault is injected:

  --case stale            the session stops: rosbag play is killed with SIGKILL; bound counted
                          from the arrival of the last /leap_motion_input frame (item c, 100 ms)
  --case kill_control     kill -9 of the control node of the current mode (item d, 50 ms)
  --case kill_regulator   kill -9 of the publishing regulator (item d, 50 ms)
  --case kill_ur_driver   kill -9 of the UR driver (item d, 50 ms)

and the arm must be at rest (every /sim/joint_states arm speed < --rest rad/s, and staying so for
0.3 s) within --bound s of it, measured in simulated time (ground-truth stamps, with the time a VM
freeze kept the simulated controller from running taken out: judge.physics_time). The limits
invariant is checked up to the fault (after it the stop may brake harder than a_max on purpose).
"""
import argparse
import os
import signal
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import numpy as np
import rosgraph
import rospy
from std_msgs.msg import String

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import judge  # noqa: E402
import systest_ros as sr  # noqa: E402

VICTIMS = {'kill_regulator': '/publishing_regulator', 'kill_ur_driver': '/ur_driver'}
CONTROL_NODE = {'reaching': '/reaching_node', 'manipulating/grasping': '/manipulating_node'}


def node_pid(name):
    master = rosgraph.Master('/stop_test')
    uri = master.lookupNode(name)
    code, msg, pid = xmlrpc.client.ServerProxy(uri).getPid('/stop_test')
    if code != 1:
        raise AssertionError('getPid of %s failed: %s' % (name, msg))
    return int(pid)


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
        player = sr.SessionPlayer(bag, log_path=os.path.join(tmp, 'rosbag_play.log'))
        # Wait for motion: 3 consecutive truth samples above the trigger speed.
        run, last_stamp, t_fault = 0, None, None
        deadline = time.monotonic() + a.timeout
        while time.monotonic() < deadline and player.running():
            stamp, speed = truth.latest_speed()
            if stamp is not None and stamp != last_stamp:
                last_stamp = stamp
                run = run + 1 if speed >= a.trigger else 0
                if run >= 3 and mode['value'] in CONTROL_NODE:
                    break
            time.sleep(0.002)
        else:
            player.kill()
            self.fail('the arm never moved faster than %.2f rad/s during the session (mode %r)'
                      % (a.trigger, mode['value']))
        if a.case == 'stale':
            player.kill()
            time.sleep(0.05)           # last frames in flight reach the recorder
            t_fault = float(truth.arrays()['hand_t'][-1])
            what = 'last hand frame'
        else:
            victim = VICTIMS.get(a.case) or CONTROL_NODE[mode['value']]
            pid = node_pid(victim)
            t_fault = rospy.get_rostime().to_sec()
            os.kill(pid, signal.SIGKILL)
            what = 'kill -9 of %s (pid %d)' % (victim, pid)
        time.sleep(1.5)
        if player.running():
            player.kill()
        d = truth.arrays()
        truth.close()
        np.savez(os.path.join(tmp, 'truth.npz'), t_fault=t_fault, **d)
        wall_delay, v_ref = judge.time_to_rest(d['js_t'], d['js_qd'], t_fault, threshold=a.rest, hold=0.3)
        # Judge on simulated time: a VM freeze stalls the simulated controller too (see judge).
        max_gap = 1.0 / rospy.get_param('/ur5_sim/truth_rate') + rospy.get_param('/ur5_sim/max_lag')
        t_phys, t_fault_phys = judge.physics_time(d['js_t'], t_fault, max_gap)
        delay, _ = judge.time_to_rest(t_phys, d['js_qd'], t_fault_phys, threshold=a.rest, hold=0.3)
        fmt = lambda x: 'never' if x is None else '%.1f ms' % (1e3 * x)  # noqa: E731
        msg = ('%s: %s at %.3f with the arm at %.3f rad/s; at rest (< %.3f rad/s) after %s of simulated '
               'time (%s wall) (bound %.0f ms); truth in %s' % (a.case, what, t_fault, v_ref, a.rest, fmt(delay),
                                                               fmt(wall_delay), 1e3 * a.bound, tmp))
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
