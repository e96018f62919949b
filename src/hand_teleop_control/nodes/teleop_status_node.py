#!/usr/bin/env python3
"""Teleop status for operator consoles and Unity clients (issue 7): aggregates the control nodes'
status, the gripper status, the arm's joint speeds and the mode into one message (the logic is in
hand_teleop_control.teleop_status).

Sub: /reaching_node/status, /manipulating_node/status (hand_teleop_msgs/ArmStatus),
     /grasping_node/status (hand_teleop_msgs/GraspStatus),
     /SModelRobotInput (hand_teleop_msgs/SModel_robot_input), /joint_states (sensor_msgs/JointState),
     /system_mode (std_msgs/String).
Pub: /teleop/status (hand_teleop_msgs/TeleopStatus) at ~status_rate and at once when the mode, the
     software stop or object_detected changes (a Unity client can play the grasp cue on the edge).
"""

import threading
import time

import rospy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from hand_teleop_common import node_runner
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_common.vocabulary import JOINT_STATES_TOPIC, SYSTEM_MODE_TOPIC
from hand_teleop_control.teleop_status import StatusConfig, TeleopStatusAggregator, next_publication, param_specs
from hand_teleop_gripper.robotiq_registers import STATUS_FIELDS
from hand_teleop_msgs.msg import ArmStatus, GraspStatus, SModel_robot_input, TeleopStatus

ARM_NODES = ('/reaching_node', '/manipulating_node')


class TeleopStatusNode:
    def __init__(self):
        self.ns = load_private_params(param_specs())
        self.agg = TeleopStatusAggregator(StatusConfig.from_ns(self.ns))
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self.pub = rospy.Publisher('/teleop/status', TeleopStatus, queue_size=5)
        for node in ARM_NODES:
            rospy.Subscriber(node + '/status', ArmStatus, self._on_arm, callback_args=node, queue_size=5)
        rospy.Subscriber('/grasping_node/status', GraspStatus, self._on_grasp, queue_size=5)
        rospy.Subscriber('/SModelRobotInput', SModel_robot_input, self._on_gripper, queue_size=5)
        rospy.Subscriber(JOINT_STATES_TOPIC, JointState, self._on_joints, queue_size=5)
        rospy.Subscriber(SYSTEM_MODE_TOPIC, String, self._on_mode, queue_size=5)

    def _feed(self, fn, *args):
        try:
            with self.lock:
                urgent = fn(*args, time.monotonic())
        except Exception as e:  # bad input never kills the node
            rospy.logerr_throttle(5.0, 'teleop_status_node: dropped an input: %r' % (e,))
            return
        if urgent:
            self.wake.set()

    def _on_arm(self, msg, node):
        self._feed(self.agg.on_arm_status, node, msg)

    def _on_grasp(self, msg):
        self._feed(self.agg.on_grasp_status, msg)

    def _on_gripper(self, msg):
        self._feed(self.agg.on_gripper_input, {k: getattr(msg, k) for k in STATUS_FIELDS})

    def _on_joints(self, msg):
        self._feed(self.agg.on_joint_state, msg.position, msg.velocity)

    def _on_mode(self, msg):
        self._feed(self.agg.on_mode, msg.data)

    def spin(self, stop):
        period = 1.0 / self.ns.status_rate
        next_pub = time.monotonic()
        while node_runner.running(stop):
            self.wake.wait(max(0.0, next_pub - time.monotonic()))
            self.wake.clear()
            now = time.monotonic()
            with self.lock:
                s = self.agg.snapshot(now)
            msg = TeleopStatus(**s)
            msg.header.stamp = rospy.Time.now()
            try:
                self.pub.publish(msg)
            except rospy.ROSException:
                break  # shutting down
            next_pub = next_publication(next_pub, period, now)


if __name__ == '__main__':
    _stop = node_runner.init_node('teleop_status_node')
    try:
        TeleopStatusNode().spin(_stop)
    finally:
        node_runner.shutdown()
