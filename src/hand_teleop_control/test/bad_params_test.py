#!/usr/bin/env python3
"""rostest: nodes given a bad parameter refuse to start (exit), so nothing advertises their outputs."""

import time
import unittest

import rosgraph
import rospy
import rostest


class BadParamsTest(unittest.TestCase):
    def test_nodes_refuse_to_start(self):
        rospy.init_node('bad_params_test')
        time.sleep(4.0)  # give the nodes time to start (and exit)
        master = rosgraph.Master('/bad_params_test')
        pubs = {t: n for t, n in master.getSystemState()[0]}
        for topic in ('/joint_speed_temp', '/SModelRobotOutput', '/system_mode'):
            self.assertNotIn(topic, pubs, '%s is advertised by %s' % (topic, pubs.get(topic)))
        nodes = set(n for _, ns in master.getSystemState()[0] for n in ns)
        for n in ('/reaching_node', '/manipulating_node', '/grasping_node', '/gesture_mode_node'):
            self.assertNotIn(n, nodes)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'bad_params', BadParamsTest)
