#!/usr/bin/env python3
"""rostest: ur_driver_node against a fake UR realtime server run in this test. Checks
/joint_states from the packets (names, values, ~125 Hz), speedj lines for /joint_speed
(ur_modern_driver semantics), ignored bad messages, stopj on stale input, no stale joint_states
while disconnected, and reconnect."""

import math
import re
import socket
import threading
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_ur_driver import ur_protocol as up

PORT = 25003
JOINTS = list(JOINT_NAMES)


class FakeController:
    """Accepts one client at a time, streams realtime packets at 125 Hz, logs received lines."""

    def __init__(self):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(('127.0.0.1', PORT))
        self.sock.listen(2)
        self.sock.settimeout(0.1)
        self.lines = []  # (monotonic time, line)
        self.lock = threading.Lock()
        self.streaming = threading.Event()
        self.streaming.set()
        self.kick = threading.Event()  # close the current connection
        self.connections = 0
        self.stop = threading.Event()
        threading.Thread(target=self.run, daemon=True).start()

    def run(self):
        while not self.stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.connections += 1
            self.kick.clear()
            self.serve(conn)

    def serve(self, conn):
        conn.setblocking(False)
        buf, k, t_next = b'', 0, time.monotonic()
        try:
            while not self.stop.is_set() and not self.kick.is_set():
                now = time.monotonic()
                if now >= t_next:
                    t_next += 0.008
                    if self.streaming.is_set():
                        k += 1
                        q = [0.1 * (i + 1) + 1e-4 * k for i in range(6)]
                        conn.sendall(
                            up.pack_realtime(
                                {
                                    'time': 0.008 * k,
                                    'q_actual': q,
                                    'qd_actual': [0.5] * 6,
                                    'i_actual': [1.25] * 6,
                                    'tool_vector_actual': [0.4, 0.1, 0.3, 0.0, 0.0, math.pi / 2],
                                    'robot_mode': 7.0,
                                    'safety_mode': 1.0,
                                }
                            )
                        )
                try:
                    data = conn.recv(4096)
                    if not data:
                        break
                    buf += data
                    while b'\n' in buf:
                        line, buf = buf.split(b'\n', 1)
                        with self.lock:
                            self.lines.append((time.monotonic(), line.decode()))
                except BlockingIOError:
                    pass
                time.sleep(0.001)
        except OSError:
            pass
        conn.close()

    def lines_since(self, t0):
        with self.lock:
            return [l for t, l in self.lines if t >= t0]


SPEEDJ = re.compile(r'^speedj\(\[([^\]]*)\],([^,]*),([^,]*)\)$')


def parse_speedj(line):
    line = line.strip()  # the driver sends speedj inside a program (speedj, then stopj)
    m = SPEEDJ.match(line)
    return ([float(x) for x in m.group(1).split(',')], float(m.group(2)), float(m.group(3))) if m else None


def traj(vel, acc=()):
    msg = JointTrajectory(joint_names=JOINTS)
    msg.points.append(JointTrajectoryPoint(velocities=list(vel), accelerations=list(acc)))
    return msg


class URDriverWiring(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ctl = FakeController()

    def setUp(self):
        self.js = []
        self.lock = threading.Lock()
        self.mode = []
        self.sub = rospy.Subscriber('/joint_states', JointState, self.on_js, tcp_nodelay=True)
        self.connected = []
        self.sub_mode = rospy.Subscriber('/ur_driver/robot_mode', String, lambda m: self.mode.append(m.data))
        self.sub_conn = rospy.Subscriber('/ur_driver/connected', Bool, lambda m: self.connected.append(m.data))
        self.pub = rospy.Publisher('/joint_speed', JointTrajectory, queue_size=10, tcp_nodelay=True)
        deadline = time.monotonic() + 15.0
        while (self.pub.get_num_connections() == 0 or not self.js) and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertGreater(self.pub.get_num_connections(), 0, 'driver never subscribed /joint_speed')
        self.assertTrue(self.js, 'no /joint_states from the driver')

    def on_js(self, msg):
        with self.lock:
            self.js.append((time.monotonic(), msg))

    def js_since(self, t0):
        with self.lock:
            return [m for t, m in self.js if t >= t0]

    def wait_lines(self, t0, pred, timeout=2.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            hits = [l for l in self.ctl.lines_since(t0) if pred(l)]
            if hits:
                return hits
            time.sleep(0.005)
        return []

    def test_1_joint_states_from_packets(self):
        t0 = time.monotonic()
        time.sleep(1.0)
        msgs = self.js_since(t0)
        self.assertGreater(len(msgs), 60, 'joint_states rate far below 125 Hz: %d in 1 s' % len(msgs))
        m = msgs[-1]
        self.assertEqual(list(m.name), JOINTS)
        for i in range(6):
            self.assertAlmostEqual(m.position[i] - 1e-4 * round((m.position[0] - 0.1) / 1e-4), 0.1 * (i + 1), 6)
        self.assertEqual(list(m.velocity), [0.5] * 6)
        self.assertEqual(list(m.effort), [1.25] * 6)
        stamps = [x.header.stamp for x in msgs]
        back = [(a.to_sec(), b.to_sec()) for a, b in zip(stamps, stamps[1:]) if b <= a]
        self.assertEqual(back, [], 'joint_states stamps not strictly increasing')
        end = time.monotonic() + 2.0
        while 'RUNNING' not in self.mode and time.monotonic() < end:
            time.sleep(0.01)
        self.assertIn('RUNNING', self.mode)

    def test_2_speedj_semantics(self):
        t0 = time.monotonic()
        self.pub.publish(traj([0.1, -0.2, 0.3, 0, 0, 0.05], [1.0, 3.0]))
        hits = self.wait_lines(t0, lambda l: l.strip().startswith('speedj'))
        self.assertTrue(hits, 'no speedj reached the controller')
        qd, a, t = parse_speedj(hits[0])
        self.assertEqual(qd, [0.1, -0.2, 0.3, 0.0, 0.0, 0.05])
        self.assertEqual(a, 3.0)  # max(accelerations)
        self.assertEqual(t, 0.02)  # speedj_time
        # No accelerations -> default_acceleration.
        t1 = time.monotonic()
        self.pub.publish(traj([0.2] * 6))
        hits = self.wait_lines(t1, lambda l: l.strip().startswith('speedj([0.200000'))
        self.assertTrue(hits)
        self.assertEqual(parse_speedj(hits[0])[1], 10.0)

    def test_3_bad_messages_ignored(self):
        t0 = time.monotonic()
        for bad in (
            traj([0.7] * 5),
            traj([0.7] * 6, [math.nan]),
            traj([math.nan] + [0.7] * 5),
            JointTrajectory(joint_names=JOINTS),
        ):
            self.pub.publish(bad)
            time.sleep(0.1)  # one at a time: the driver keeps only the newest message
        time.sleep(0.3)
        self.assertFalse([l for l in self.ctl.lines_since(t0) if '0.700000' in l])

    def test_4_stale_input_stops(self):
        t0 = time.monotonic()
        for _ in range(10):  # 125 Hz input for 80 ms, then silence
            self.pub.publish(traj([0.3] * 6, [2.0]))
            time.sleep(0.008)
        hits = self.wait_lines(t0, lambda l: l.startswith('stopj'), timeout=2.0)
        self.assertEqual(hits[:1], ['stopj(%f)' % rospy.get_param('/ur_driver/stop_acceleration')])
        lines = self.ctl.lines_since(t0)
        n_speedj = len([l for l in lines if l.strip().startswith('speedj([0.300000')])
        self.assertGreater(n_speedj, 5)
        # After the stop nothing is sent any more.
        t1 = time.monotonic()
        time.sleep(0.3)
        self.assertEqual(self.ctl.lines_since(t1), [])

    def test_5_no_stale_state_and_reconnect(self):
        self.ctl.streaming.clear()  # controller goes silent (still connected)
        time.sleep(0.1)
        t0 = time.monotonic()
        time.sleep(0.3)
        self.assertEqual(self.js_since(t0), [], 'joint_states published without new packets')
        n = self.ctl.connections
        self.ctl.streaming.set()
        self.ctl.kick.set()  # drop the connection
        end = time.monotonic() + 5.0
        while self.ctl.connections == n and time.monotonic() < end:
            time.sleep(0.01)
        self.assertGreater(self.ctl.connections, n, 'driver did not reconnect')
        t1 = time.monotonic()
        time.sleep(0.5)
        self.assertGreater(len(self.js_since(t1)), 20)
        self.assertIn(False, self.connected)  # the loss was reported ...
        self.assertEqual(self.connected[-1], True)  # ... and the reconnect
        self.assertIn('NO_CONNECTION', self.mode)
        self.assertEqual(self.mode[-1], 'RUNNING')


if __name__ == '__main__':
    rospy.init_node('ur_driver_wiring_test')
    rostest.rosrun('hand_teleop_ur_driver', 'ur_driver_wiring', URDriverWiring)
