#!/usr/bin/env python3
"""Grasping control (the paper's Algorithm 3): while /system_mode is "manipulating/grasping",
each new hand frame maps grab_strength to the finger position request (rPRA=rPRB=rPRC = f_P)
and the grab speed to the finger speed (rSPx = f_S) on /SModelRobotOutput, with rACT=1, rGTO=1
and the configured force. Nothing is published in other modes or while the hand is lost or
invalid, so the gripper holds its last command (an object is never dropped by a tracking loss).

Sub: /leap_motion_input (hand_teleop_msgs/Human_Orion), /system_mode (std_msgs/String).
Pub: /SModelRobotOutput (hand_teleop_msgs/SModel_robot_output), ~status (std_msgs/String, JSON).
"""
import json
import sys
import threading
import time

import rospy
from hand_teleop_msgs.msg import Human_Orion, SModel_robot_output
from std_msgs.msg import String

from hand_teleop_control import control_params as cp
from hand_teleop_control import node_runner
from hand_teleop_control.control_laws import MANIPULATING, GraspController
from hand_teleop_control.hand_mapping import hand_of
from hand_teleop_control.ros_params import load_private_params


class GraspingNode:
    def __init__(self):
        ns = load_private_params(cp.grasp_param_specs())
        try:
            cfg = cp.grasp_config_from(ns)
        except ValueError as e:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), e)
            sys.exit(1)
        self.ns = ns
        self.ctrl = GraspController(cfg)
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self._hand = None
        self._mode = ''
        self.counts = {}
        self.pub = rospy.Publisher('/SModelRobotOutput', SModel_robot_output, queue_size=1, tcp_nodelay=True)
        self.status_pub = rospy.Publisher('~status', String, queue_size=1)
        rospy.Subscriber('/leap_motion_input', Human_Orion, self._on_hand, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber('/system_mode', String, self._on_mode, queue_size=1, tcp_nodelay=True)

    def _on_hand(self, msg):
        with self.lock:
            self._hand = (msg, time.monotonic())
        self.wake.set()

    def _on_mode(self, msg):
        with self.lock:
            self._mode = msg.data
        self.wake.set()

    def _count(self, k):
        self.counts[k] = self.counts.get(k, 0) + 1

    def spin(self, stop):
        next_status = time.monotonic()
        last = None
        while node_runner.running(stop):
            self.wake.wait(0.1)
            self.wake.clear()
            with self.lock:
                hand, self._hand = self._hand, None
                mode = self._mode
            now = time.monotonic()
            if hand is not None:
                try:
                    last = self._handle(hand, mode)
                except Exception as e:       # bad input must not kill the node; the gripper holds
                    rospy.logerr_throttle(1.0, 'grasping_node: dropped a frame: %r' % (e,))
                    self._count('internal_error')
            if now >= next_status:
                next_status = now + 1.0
                self.status_pub.publish(String(data=json.dumps(
                    {'mode': mode, 'active': mode == MANIPULATING, 'last_command': last, 'events': self.counts})))
                self.counts = {}

    def _handle(self, hand, mode):
        msg, t_arr = hand
        if mode != MANIPULATING:
            self.ctrl.reset()
            return None
        h = hand_of(msg, self.ns.hand)
        if not h.is_present:
            self.ctrl.reset()
            self._count('hand_lost')
            return None
        stamp = msg.header.stamp.to_sec()
        regs = self.ctrl.registers(float(h.grab_strength), stamp if stamp > 0.0 else t_arr)
        if regs is None:
            self._count('invalid_hand')
            return None
        self.pub.publish(SModel_robot_output(**regs))
        self._count('commands')
        return {k: regs[k] for k in ('rPRA', 'rSPA', 'rFRA')}


if __name__ == '__main__':
    _stop = node_runner.init_node('grasping_node')
    try:
        GraspingNode().spin(_stop)
    finally:
        node_runner.shutdown()
