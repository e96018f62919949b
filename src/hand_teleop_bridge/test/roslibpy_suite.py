#!/usr/bin/env python3
"""roslibpy (PyPI) client suite against the bridge node: topics both ways (Human_Orion,
JointState, CompressedImage), service calls both ways, params, rosapi helpers, several clients,
reconnect and cleanup on disconnect. Run by test/roslibpy_suite.test. Connecting has no deadline
of its own (bridge_rostest.py says why)."""

import base64
import time

import rosgraph
import roslibpy
import rospy
import rostest
from bridge_rostest import ClassSetupTestCase, bridge_port, master_nodes_on, wait_for
from sensor_msgs.msg import CompressedImage, JointState
from std_srvs.srv import SetBool, SetBoolResponse

from hand_teleop_msgs.msg import Human_Orion

BRIDGE = '/hand_teleop_bridge'


def connect():
    ros = roslibpy.Ros('127.0.0.1', bridge_port())
    ros.run(timeout=None)  # autobahn drops a handshake stalled 5 s and roslibpy dials again
    assert ros.is_connected
    return ros


class RoslibpySuite(ClassSetupTestCase):
    ros = None

    @classmethod
    def setUpSuite(cls):
        rospy.init_node('roslibpy_suite')
        cls.ros = connect()

    @classmethod
    def tearDownClass(cls):
        if cls.ros is not None:
            cls.ros.terminate()

    def test_ros_to_client_joint_state(self):
        pub = rospy.Publisher('/joint_states', JointState, queue_size=10)
        got = []
        sub = roslibpy.Topic(self.ros, '/joint_states', 'sensor_msgs/JointState', queue_length=1)
        sub.subscribe(got.append)
        names = ['shoulder_pan_joint', 'elbow_joint']

        def pump():
            pub.publish(JointState(name=names, position=[0.5, -1.25], velocity=[0.0, 0.1], effort=[]))
            return bool(got)

        self.assertTrue(wait_for(pump, 10, 0.05))
        m = got[-1]
        self.assertEqual(m['name'], names)
        self.assertEqual(m['position'], [0.5, -1.25])
        self.assertIn('stamp', m['header'])
        sub.unsubscribe()

    def test_client_to_ros_human_orion(self):
        got = []
        rospy.Subscriber('/leap_motion_input', Human_Orion, got.append)
        topic = roslibpy.Topic(self.ros, '/leap_motion_input', 'hand_teleop_msgs/Human_Orion')
        topic.advertise()
        msg = {
            'header': {'frame_id': 'Unity'},
            'lmc_frame_id': 77,
            'nr_of_hands': 1,
            'right_hand': {
                'is_present': True,
                'grab_strength': 0.75,
                'palm_velocity': [0.1, 0.2, 0.3],
                'palm_center': {'x': 0.01, 'y': 0.25, 'z': 0.1},
            },
        }

        def pump():
            topic.publish(roslibpy.Message(msg))
            return bool(got)

        self.assertTrue(wait_for(pump, 10, 0.1))
        m = got[-1]
        self.assertEqual(m.lmc_frame_id, 77)
        self.assertTrue(m.right_hand.is_present)
        self.assertAlmostEqual(m.right_hand.grab_strength, 0.75, places=6)
        self.assertAlmostEqual(m.right_hand.palm_center.y, 0.25)
        self.assertEqual(m.header.frame_id, 'Unity')
        self.assertGreater(m.header.stamp.to_sec(), 0)  # stamped by the bridge: header object present
        topic.unadvertise()

    def test_compressed_image_both_ways(self):
        jpeg = bytes([0xFF, 0xD8, 0xFF, 0xE0]) + bytes(range(256)) * 20 + bytes([0xFF, 0xD9])
        pub = rospy.Publisher('/camera1/image/compressed', CompressedImage, queue_size=2)
        got = []
        sub = roslibpy.Topic(self.ros, '/camera1/image/compressed', 'sensor_msgs/CompressedImage')
        sub.subscribe(got.append)

        def pump():
            pub.publish(CompressedImage(format='jpeg', data=jpeg))
            return bool(got)

        self.assertTrue(wait_for(pump, 10, 0.1))
        self.assertEqual(base64.b64decode(got[-1]['data']), jpeg)
        self.assertEqual(got[-1]['format'], 'jpeg')
        sub.unsubscribe()
        back = []
        rospy.Subscriber('/test/image', CompressedImage, back.append)
        out = roslibpy.Topic(self.ros, '/test/image', 'sensor_msgs/CompressedImage')
        out.advertise()

        def pump2():
            out.publish(roslibpy.Message({'format': 'png', 'data': base64.b64encode(jpeg).decode()}))
            return bool(back)

        self.assertTrue(wait_for(pump2, 10, 0.1))
        self.assertEqual(back[-1].data, jpeg)
        out.unadvertise()

    def test_service_call_client_to_ros(self):
        rospy.Service('/test/set_flag', SetBool, lambda req: SetBoolResponse(success=req.data, message='flag'))
        svc = roslibpy.Service(self.ros, '/test/set_flag', 'std_srvs/SetBool')
        resp = svc.call(roslibpy.ServiceRequest({'data': True}), timeout=10)
        self.assertEqual(resp['success'], True)
        self.assertEqual(resp['message'], 'flag')

    def test_service_call_to_missing_service_fails(self):
        svc = roslibpy.Service(self.ros, '/test/does_not_exist', 'std_srvs/SetBool')
        with self.assertRaises(Exception):
            svc.call(roslibpy.ServiceRequest({}), timeout=10)

    def test_service_provided_by_client(self):
        svc = roslibpy.Service(self.ros, '/test/unity_service', 'std_srvs/SetBool')

        def handler(req, resp):
            resp['success'] = not req['data']
            resp['message'] = 'from roslibpy'
            return True

        svc.advertise(handler)
        rospy.wait_for_service('/test/unity_service', 10)
        proxy = rospy.ServiceProxy('/test/unity_service', SetBool)
        r = proxy(False)
        self.assertTrue(r.success)
        self.assertEqual(r.message, 'from roslibpy')
        svc.unadvertise()
        self.assertTrue(
            wait_for(
                lambda: (
                    not rosgraph.Master('/t').getSystemState()[2]
                    or '/test/unity_service' not in [s for s, _ in rosgraph.Master('/t').getSystemState()[2]]
                )
            )
        )

    def test_params(self):
        p = roslibpy.Param(self.ros, '/test/gain')
        p.set({'kp': 2.5, 'axes': [1, 2]})
        self.assertTrue(wait_for(lambda: rospy.has_param('/test/gain')))
        self.assertEqual(rospy.get_param('/test/gain'), {'kp': 2.5, 'axes': [1, 2]})
        self.assertEqual(p.get(), {'kp': 2.5, 'axes': [1, 2]})
        rospy.set_param('/test/from_ros', 'hello')
        self.assertEqual(roslibpy.Param(self.ros, '/test/from_ros').get(), 'hello')
        self.assertIsNone(roslibpy.Param(self.ros, '/test/missing').get())
        self.assertIn('/test/from_ros', self.ros.get_params())
        p.delete()
        self.assertTrue(wait_for(lambda: not rospy.has_param('/test/gain')))
        # outside param_write_globs: refused
        try:
            roslibpy.Param(self.ros, '/forbidden').set(1)
        except Exception:
            pass
        time.sleep(0.5)
        self.assertFalse(rospy.has_param('/forbidden'))

    def test_rosapi_helpers(self):
        pub = rospy.Publisher('/joint_states', JointState, queue_size=1)
        self.assertTrue(wait_for(lambda: '/joint_states' in self.ros.get_topics()))
        self.assertEqual(self.ros.get_topic_type('/joint_states'), 'sensor_msgs/JointState')
        self.assertIn('/joint_states', self.ros.get_topics_for_type('sensor_msgs/JointState'))
        services = self.ros.get_services()
        self.assertIn('/rosapi/get_param', services)
        self.assertEqual(self.ros.get_service_type('/rosapi/get_param'), 'hand_teleop_bridge/GetParam')
        details = self.ros.get_message_details('hand_teleop_msgs/Human_Orion')
        types = [t['type'] for t in details['typedefs']]
        self.assertEqual(types[0], 'hand_teleop_msgs/Human_Orion')
        self.assertIn('geometry_msgs/Point', types)
        t = self.ros.get_time()
        self.assertAlmostEqual(t['secs'] + t['nsecs'] * 1e-9, time.time(), delta=5)
        self.assertIn('/roslibpy_suite', self.ros.get_nodes())
        req = self.ros.get_service_request_details('std_srvs/SetBool')
        self.assertEqual(req['typedefs'][0]['fieldnames'], ['data'])
        del pub

    def test_several_clients_same_topic(self):
        pub = rospy.Publisher('/teleop/status', JointState, queue_size=10)
        clients = [connect() for _ in range(3)]
        got = [[] for _ in clients]
        topics = []
        for c, g in zip(clients, got):
            t = roslibpy.Topic(c, '/teleop/status', 'sensor_msgs/JointState')
            t.subscribe(g.append)
            topics.append(t)

        def pump():
            pub.publish(JointState(name=['x']))
            return all(got)

        self.assertTrue(wait_for(pump, 10, 0.1))
        for c in clients:
            c.close()

    def test_reconnect_and_cleanup_on_disconnect(self):
        counts = []
        from std_msgs.msg import Int32

        rospy.Subscriber(BRIDGE + '/client_count', Int32, lambda m: counts.append(m.data))
        # only the suite's own client is connected once earlier tests' closes are processed
        self.assertTrue(wait_for(lambda: bool(counts) and counts[-1] == 1))
        base = 1
        pub = rospy.Publisher('/teleop/reconnect', JointState, queue_size=10)
        for attempt in range(2):  # connect, use, drop; then again
            c = connect()
            self.assertTrue(wait_for(lambda: counts[-1] == base + 1))
            got = []
            t = roslibpy.Topic(c, '/teleop/reconnect', 'sensor_msgs/JointState')
            t.subscribe(got.append)
            adv = roslibpy.Topic(c, '/test/owned_by_client', 'std_msgs/String')
            adv.advertise()

            def pump(attempt=attempt, got=got):
                pub.publish(JointState(name=[str(attempt)]))
                return bool(got)

            self.assertTrue(wait_for(pump, 10, 0.1))
            self.assertTrue(wait_for(lambda: master_nodes_on('/test/owned_by_client', 'pub') == [BRIDGE]))
            c.close()
            self.assertTrue(wait_for(lambda: counts[-1] == base))
            # the bridge's ROS subscriber went away with its only client
            self.assertTrue(wait_for(lambda: BRIDGE not in master_nodes_on('/teleop/reconnect', 'sub')))
        # the client-owned publisher is unregistered after unregister_timeout (1 s here)
        self.assertTrue(wait_for(lambda: BRIDGE not in master_nodes_on('/test/owned_by_client', 'pub'), 10))

    def test_allow_list_refuses_quietly_for_roslibpy(self):
        got = []
        rospy.Subscriber('/joint_speed', JointState, got.append)
        t = roslibpy.Topic(self.ros, '/joint_speed', 'sensor_msgs/JointState')
        t.advertise()
        for _ in range(5):
            t.publish(roslibpy.Message({'name': ['no']}))
            time.sleep(0.1)
        time.sleep(0.5)
        self.assertEqual(got, [])
        self.assertTrue(self.ros.is_connected)
        self.assertNotIn(BRIDGE, master_nodes_on('/joint_speed', 'pub'))


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_bridge', 'roslibpy_suite', RoslibpySuite)
