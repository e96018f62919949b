#!/usr/bin/env python3
"""rostest: launch/control.launch starts all four nodes with their YAMLs, each advertising its
outputs, and only the node of the active mode commands /joint_speed_temp."""
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
from hand_teleop_msgs.msg import Human_Orion
from std_msgs.msg import String

from teleop_test_utils import FakeArm, human, mode_publisher, stream, wait_for


class ControlLaunchTest(unittest.TestCase):
    def test_all_nodes_up_and_gated(self):
        rospy.init_node('control_launch_test')
        master = rosgraph.Master('/control_launch_test')

        def pubs():
            return {t: set(n) for t, n in master.getSystemState()[0]}
        want = {'/joint_speed_temp': {'/reaching_node', '/manipulating_node'},
                '/SModelRobotOutput': {'/grasping_node'}, '/system_mode': {'/gesture_mode_node'},
                '/reaching_node/status': {'/reaching_node'}, '/manipulating_node/status': {'/manipulating_node'}}
        self.assertTrue(wait_for(lambda: all(want[t] <= pubs().get(t, set()) for t in want), 30.0), pubs())

        arm = FakeArm()
        hand_pub = rospy.Publisher('/leap_motion_input', Human_Orion, queue_size=10, tcp_nodelay=True)
        mode_pub = mode_publisher()
        self.assertTrue(wait_for(lambda: hand_pub.get_num_connections() >= 3, 20.0))
        time.sleep(0.5)
        mode_pub.publish(String(data='reaching'))
        time.sleep(0.2)
        x0 = arm.tool()[0, 3]
        # Left fist moving forward (reaching follows), right hand absent (no gesture).
        stream(hand_pub, 0.3, lambda el: human(left=dict(pos=(0.0, 0.2, 0.0), grab=1.0)))
        stream(hand_pub, 0.6, lambda el: human(left=dict(pos=(0.0, 0.2, 0.1 * el), grab=1.0)))
        stream(hand_pub, 0.4, lambda el: human(left=dict(pos=(0.0, 0.2, 0.06), grab=1.0)))
        self.assertAlmostEqual(arm.tool()[0, 3] - x0, 0.06, delta=0.015)

        # Hand-over while moving: reaching -> manipulating/grasping with the hand still moving. The
        # manipulating node starts from the measured joint speed: no jump in the commanded speed.
        t1 = time.monotonic()
        stream(hand_pub, 0.4, lambda el: human(left=dict(pos=(0.0, 0.2, 0.06 + 0.1 * el), grab=1.0)))
        mode_pub.publish(String(data='manipulating/grasping'))
        stream(hand_pub, 0.5, lambda el: human(left=dict(pos=(0.0, 0.2, 0.10 + 0.1 * el), grab=1.0)))
        cmds = arm.since(t1)
        speeds = np.array([c[1] for c in cmds])
        times = np.array([c[0] for c in cmds])
        self.assertGreater(np.max(np.abs(speeds)), 0.05, 'the arm should be moving across the switch')
        steps = np.max(np.abs(np.diff(speeds, axis=0)), axis=1)
        allowed = 3.0 * np.maximum(np.diff(times), 0.009) + 0.03   # a_max 3 rad/s^2 (+ receive jitter)
        self.assertTrue(np.all(steps <= allowed), 'speed jump at the mode switch: %.3f rad/s' % steps.max())


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_control', 'control_launch', ControlLaunchTest)
