#!/usr/bin/env python3
"""rostest for ur5_sim_node: ground-truth topics and their /sim/time, three JPEG camera streams with camera_info,
robot_description, TF from robot_state_publisher, the realtime port, and /sim/reset."""

import socket
import struct
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, JointState, TimeReference
from std_srvs.srv import Trigger


def collect(topic, mtype, n, timeout=20.0):
    msgs = []
    sub = rospy.Subscriber(topic, mtype, msgs.append)
    deadline = time.time() + timeout
    while len(msgs) < n and time.time() < deadline and not rospy.is_shutdown():
        time.sleep(0.02)
    sub.unregister()
    return msgs


class SimTopics(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('sim_topics_test')
        cls.rt_port = rospy.get_param('~realtime_port')

    def test_joint_states_truth(self):
        msgs = collect('/sim/joint_states', JointState, 20)
        self.assertGreaterEqual(len(msgs), 20)
        m = msgs[-1]
        self.assertEqual(
            m.name[:6],
            [
                'shoulder_pan_joint',
                'shoulder_lift_joint',
                'elbow_joint',
                'wrist_1_joint',
                'wrist_2_joint',
                'wrist_3_joint',
            ],
        )
        self.assertEqual(len(m.name), 17)
        q0 = [-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324]
        for a, b in zip(m.position[:6], q0):
            self.assertAlmostEqual(a, b, delta=0.01)
        rate = (len(msgs) - 1) / (msgs[-1].header.stamp - msgs[0].header.stamp).to_sec()
        self.assertGreater(rate, 20.0)

    def test_sim_time_pairs_the_truth(self):
        """Every truth tick's /sim/time carries its stamp; simulated time advances one truth period."""
        times = []
        sub = rospy.Subscriber('/sim/time', TimeReference, times.append, queue_size=100)
        msgs = collect('/sim/joint_states', JointState, 20)
        time.sleep(0.2)
        sub.unregister()
        ref = {m.header.stamp: m for m in times}
        later = [m for m in msgs if times and m.header.stamp >= times[0].header.stamp]
        self.assertGreaterEqual(len(later), 10)
        for m in later:
            self.assertIn(m.header.stamp, ref, 'no /sim/time for the truth stamped %s' % m.header.stamp)
        period = 1.0 / rospy.get_param('/ur5_sim/truth_rate')
        steps = [(b.time_ref - a.time_ref).to_sec() for a, b in zip(times, times[1:])]
        self.assertTrue(all(abs(s - period) < 1e-6 for s in steps), steps)
        self.assertEqual(times[-1].source, 'ur5_sim')

    def test_poses(self):
        tcp = collect('/sim/tcp_pose', PoseStamped, 3)
        can = collect('/sim/canister_pose', PoseStamped, 3)
        self.assertTrue(tcp and can)
        self.assertEqual(tcp[-1].header.frame_id, 'base_link')
        # Q0 puts tool0 about 0.39 m in front of the base (base_link x forward)
        self.assertAlmostEqual(tcp[-1].pose.position.x, 0.39, delta=0.02)
        self.assertAlmostEqual(can[-1].pose.position.z, 0.0575, delta=0.005)  # standing on the table

    def test_cameras(self):
        for n in (1, 2, 3):
            imgs = collect('/camera%d/image/compressed' % n, CompressedImage, 5)
            infos = collect('/camera%d/camera_info' % n, CameraInfo, 2)
            self.assertGreaterEqual(len(imgs), 5, 'camera%d' % n)
            self.assertEqual(imgs[-1].format, 'jpeg')
            self.assertEqual(bytes(imgs[-1].data[:3]), b'\xff\xd8\xff')
            self.assertTrue(infos)
            self.assertEqual((infos[-1].width, infos[-1].height), (320, 240))

    def test_robot_description_and_tf(self):
        import tf2_ros

        self.assertIn('ur5_robotiq_cell', rospy.get_param('/robot_description'))
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        t = buf.lookup_transform('base_link', 'tool0', rospy.Time(0), rospy.Duration(10.0))
        self.assertAlmostEqual(t.transform.translation.x, 0.39, delta=0.02)

    def test_realtime_port_and_reset(self):
        s = socket.create_connection(('127.0.0.1', self.rt_port), timeout=5.0)
        try:

            def packet():
                head = b''
                while len(head) < 4:
                    head += s.recv(4 - len(head))
                size = struct.unpack('>i', head)[0]
                body = b''
                while len(body) < size - 4:
                    body += s.recv(size - 4 - len(body))
                return size, struct.unpack('>%dd' % ((size - 4) // 8), body)

            size, d = packet()
            self.assertEqual(size, 1060)
            s.sendall(b'speedj([0.3,0,0,0,0,0], 3.0, 2.0)\n')
            for _ in range(75):  # 0.6 s of packets, read as they come (no stale backlog)
                _, d = packet()
            q_moved = d[31]
            self.assertGreater(abs(q_moved + 0.1269), 0.03)
            rospy.wait_for_service('/sim/reset', 5.0)
            self.assertTrue(rospy.ServiceProxy('/sim/reset', Trigger)().success)
            for _ in range(60):
                _, d = packet()
            self.assertAlmostEqual(d[31], -0.1269, delta=1e-3)
        finally:
            s.close()


if __name__ == '__main__':
    rostest.rosrun('ur5_sim', 'sim_topics', SimTopics)
