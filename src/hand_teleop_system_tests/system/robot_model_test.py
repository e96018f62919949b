#!/usr/bin/env python3
"""System test (issue 11 item 7): the bringup's robot model and TF are the same, sim or real.

--bringup real (robot_model_real.test): bringup sim:=false, the robot being ur5_sim started apart.
--bringup sim  (robot_model_sim.test):  bringup sim:=true as the system tests run it.
Checks: /robot_description is set, parses with urdfdom (`check_urdf`, the parser
robot_state_publisher uses) and is the robot_description model (arm joints as /joint_states names
them, Robotiq finger joints for the console, no pybullet-only parts); every TF frame has exactly one
publisher and /tf only robot_state_publisher; TF base_link -> tool0 equals the simulator's truth
(/sim/tcp_pose) at rest, while the arm moves on /joint_speed_temp, and at rest again elsewhere.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import xml.etree.ElementTree as ET

import numpy as np
import rosgraph
import rospy
import rostest
import systest_ros
import tf2_ros
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from hand_teleop_kinematics import so3

ARM_JOINTS = list(systest_ros.ARM_JOINTS)
FINGER_JOINTS = ['finger_%s_joint_%d' % (f, i) for f in ('1', '2', 'middle') for i in (1, 2, 3)]

# At rest the TF and the truth come from the same joint angles (the UR driver reads q_actual as
# float64 from the realtime packet) through two implementations of the same URDF (KDL in
# robot_state_publisher, pybullet's link frames in the simulator): they agree to rounding, so
# anything above 0.1 mm / 1 mrad is a wrong model or wiring (joint order, an offset, a stale TF).
REST_POS_TOL = 1e-4  # m
REST_ROT_TOL = 1e-3  # rad
# Moving, TF at a stamp shows the arm as the UR driver received it, stamped on arrival: up to
# MOVE_LAG earlier than the truth of the same stamp, so |TF - truth| <= REST_POS_TOL + v * MOVE_LAG
# with v the highest TCP speed in the MOVE_LAG before. The arrival is later than the simulator tick
# by the loopback transport (< 1 ms), the tick's own lateness (the simulator catches up <= 10 ms,
# system_test.yaml max_lag) and the driver's reader wake-up; robot_state_publisher thins TF to
# 24 ms steps that tf2 interpolates (second order: < 0.1 mm here). 25 ms, about one TF step, passes
# those and fails a TF a step stale or more, and any wrong joint (cm off).
MOVE_LAG = 0.025  # s
MOVE_SPEED = 0.3  # rad/s, peak joint speed of MOTION
MOTION = np.array([1.0, -0.6, 0.8, -1.0, 1.0, 1.0])  # joint speed directions of the motion
MOTION_TIME = 3.0  # s: sin^2 speed ramp up and down (zero speed at both ends)


class FramePublishers:
    """Which node publishes which child frame on /tf and /tf_static (from the connection header)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.seen = {}  # (topic, child_frame) -> set of caller ids
        self._subs = [
            rospy.Subscriber(t, TFMessage, self._on, callback_args=t, queue_size=200) for t in ('/tf', '/tf_static')
        ]

    def _on(self, msg, topic):
        caller = msg._connection_header.get('callerid', '?')
        with self.lock:
            for t in msg.transforms:
                self.seen.setdefault((topic, t.child_frame_id.lstrip('/')), set()).add(caller)

    def frames(self):
        with self.lock:
            return {k: set(v) for k, v in self.seen.items()}


class RobotModel(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('robot_model_test')
        cls.truth = systest_ros.TruthLog()
        cls.frames = FramePublishers()
        cls.buf = tf2_ros.Buffer(cache_time=rospy.Duration(120.0))
        cls.listener = tf2_ros.TransformListener(cls.buf)
        cls.cmd = rospy.Publisher('/joint_speed_temp', JointTrajectory, queue_size=10, tcp_nodelay=True)
        systest_ros.wait_for_cell(cls.truth)
        systest_ros.realtime_priority()  # as the other system tests and a robot PC run the graph
        systest_ros.wait_for(
            lambda: cls.buf.can_transform('base_link', 'tool0', rospy.Time(0)), 30.0, 'TF base_link -> tool0'
        )

    # -- robot_description ------------------------------------------------------------------
    def test_robot_description_parses(self):
        xml = rospy.get_param('/robot_description')
        with tempfile.NamedTemporaryFile('w', suffix='.urdf', delete=False) as f:
            f.write(xml)
        try:
            out = subprocess.run(['check_urdf', f.name], capture_output=True, text=True, timeout=30)
        finally:
            os.unlink(f.name)
        self.assertEqual(out.returncode, 0, 'check_urdf: %s %s' % (out.stdout, out.stderr))
        self.assertIn('robot name is: ur5_robotiq_cell', out.stdout)
        self.assertIn('root Link: world', out.stdout)
        root = ET.fromstring(xml)
        joints = {j.get('name') for j in root.iter('joint')}
        links = {link.get('name') for link in root.iter('link')}
        self.assertTrue(set(ARM_JOINTS) <= joints, 'arm joints (the /joint_states names) missing')
        self.assertTrue(set(FINGER_JOINTS) <= joints, 'Robotiq finger joints missing (console view)')
        self.assertTrue({'table', 'base_link', 'tool0', 'palm'} <= links)
        self.assertFalse(list(root.iter('contact')), 'pybullet <contact> blocks: simulator parts in it')
        self.assertNotIn('canister', links)

    def test_one_publisher_per_frame(self):
        time.sleep(2.0)  # a few /tf messages (the latched /tf_static is at once)
        frames = self.frames.frames()
        dup = {k: v for k, v in frames.items() if len(v) != 1}
        self.assertFalse(dup, 'frames with several publishers: %s' % dup)
        children = [c for _, c in frames]
        self.assertEqual(len(children), len(set(children)), 'a frame on both /tf and /tf_static')
        self.assertIn(('/tf', 'wrist_3_link'), frames)
        self.assertIn(('/tf_static', 'tool0'), frames)
        master = rosgraph.Master(rospy.get_name())
        pubs = dict(master.getSystemState()[0])
        self.assertEqual(pubs.get('/tf'), ['/robot_state_publisher'])
        self.assertEqual([n for n in _node_names(master) if 'state_publisher' in n], ['/robot_state_publisher'])
        self.assertIs(rospy.get_param('/ur5_sim/set_robot_description'), False)

    # -- TF against the truth --------------------------------------------------------------
    def _tf(self, stamp):
        t = self.buf.lookup_transform('base_link', 'tool0', stamp).transform
        return (
            np.array([t.translation.x, t.translation.y, t.translation.z]),
            np.array([t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w]),
        )

    def _at_rest(self, what):
        systest_ros.wait_for(lambda: (self.truth.latest_speed()[1] or 1.0) < 1e-4, 10.0, 'arm at rest')
        time.sleep(0.3)  # TF samples after the last motion
        d = self.truth.arrays()
        p_tf, q_tf = self._tf(rospy.Time(0))
        dp = float(np.linalg.norm(p_tf - d['tcp_p'][-1]))
        dr = so3.quaternion_angle(q_tf, d['tcp_q'][-1])
        print('%s: TF - truth %.4f mm, %.4f mrad' % (what, dp * 1e3, dr * 1e3))
        self.assertLess(dp, REST_POS_TOL, '%s: TF tool0 %.3f mm from the truth' % (what, dp * 1e3))
        self.assertLess(dr, REST_ROT_TOL, '%s: TF tool0 %.3f mrad from the truth' % (what, dr * 1e3))
        return d['tcp_p'][-1]

    def _move(self):
        """MOTION on /joint_speed_temp at 125 Hz (the regulator and UR driver take it from there);
        returns (t0, t1) [s, ROS time] of the commanded motion."""
        systest_ros.wait_for(lambda: self.cmd.get_num_connections() > 0, 10.0, 'regulator on /joint_speed_temp')
        t0 = rospy.get_time()
        start = time.monotonic()
        while not rospy.is_shutdown():
            s = time.monotonic() - start
            if s > MOTION_TIME + 0.3:
                break
            v = MOVE_SPEED * math.sin(math.pi * min(s, MOTION_TIME) / MOTION_TIME) ** 2 * MOTION
            msg = JointTrajectory(joint_names=ARM_JOINTS)
            msg.header.stamp = rospy.Time.now()
            msg.points.append(JointTrajectoryPoint(velocities=v.tolist(), accelerations=[2.0] * 6))
            self.cmd.publish(msg)
            time.sleep(0.008)
        return t0, rospy.get_time()

    def test_tf_follows_truth(self):
        p_start = self._at_rest('at rest (start)')
        t0, t1 = self._move()
        p_end = self._at_rest('at rest (after the motion)')
        self.assertGreater(float(np.linalg.norm(p_end - p_start)), 0.05, 'the arm did not move')

        d = self.truth.arrays()
        sel = (d['tcp_t'] >= t0) & (d['tcp_t'] <= t1)
        ts, ps = d['tcp_t'][sel], d['tcp_p'][sel]
        self.assertGreater(len(ts), 0.5 * 125 * MOTION_TIME, 'truth samples of the motion missing')
        speed = np.linalg.norm(np.gradient(ps, ts, axis=0), axis=1)
        # |pose(t) - pose(t - lag)| <= lag * the highest speed within [t - lag, t]
        vmax = np.array([speed[(ts >= t - MOVE_LAG) & (ts <= t)].max() for t in ts])
        errs, vs, missing = [], [], 0
        for t, p, v in zip(ts, ps, vmax):
            try:
                errs.append(float(np.linalg.norm(self._tf(rospy.Time.from_sec(t))[0] - p)))
                vs.append(v)
            except tf2_ros.TransformException:
                missing += 1
        errs, vs = np.array(errs), np.array(vs)
        bounds = REST_POS_TOL + vs * MOVE_LAG
        moving = vs > 0.01
        print(
            'moving: %d samples, TCP speed <= %.3f m/s, TF - truth p50 %.2f mm p99 %.2f mm max %.2f mm, '
            'as a lag: max %.1f ms (bound %.0f ms); best-fit TF lag %.1f ms'
            % (
                len(errs),
                speed.max(),
                1e3 * np.median(errs),
                1e3 * np.percentile(errs, 99),
                1e3 * errs.max(),
                1e3 * np.max(np.maximum(errs - REST_POS_TOL, 0)[moving] / vs[moving]),
                1e3 * MOVE_LAG,
                1e3 * self._best_lag(ts, ps),
            )
        )
        self.assertLessEqual(missing, 2, '%d of %d truth stamps have no TF' % (missing, len(ts)))
        self.assertGreater(speed.max(), 0.1, 'the motion was too slow to test TF latency')
        worst = int(np.argmax(errs - bounds))
        self.assertLessEqual(
            errs[worst],
            bounds[worst],
            'TF tool0 %.2f mm from the truth at %.3f m/s (bound %.2f mm) while moving'
            % (1e3 * errs[worst], vs[worst], 1e3 * bounds[worst]),
        )

    def _best_lag(self, ts, ps):
        """Shift L [s] minimising the mean |TF(t + L) - truth(t)| (diagnostic only)."""
        best = (float('inf'), 0.0)
        for lag in np.arange(-0.01, 0.0405, 0.001):
            e = []
            for t, p in zip(ts[::5], ps[::5]):
                try:
                    e.append(np.linalg.norm(self._tf(rospy.Time.from_sec(t + lag))[0] - p))
                except tf2_ros.TransformException:
                    pass
            if e:
                best = min(best, (float(np.mean(e)), float(lag)))
        return best[1]


def _node_names(master):
    pubs, subs, srvs = master.getSystemState()
    return sorted({n for _, nodes in pubs + subs + srvs for n in nodes})


if __name__ == '__main__':
    ap = argparse.ArgumentParser()
    ap.add_argument('--bringup', choices=('real', 'sim'), required=True)  # names the result
    args, _ = ap.parse_known_args(rospy.myargv(sys.argv)[1:])
    rostest.rosrun('hand_teleop_system_tests', 'robot_model_' + args.bringup, RobotModel)
