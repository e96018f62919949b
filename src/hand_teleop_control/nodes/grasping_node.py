#!/usr/bin/env python3
"""Grasping control node (the paper's Algorithm 3): the ROS wiring of hand_teleop_control.grasp_policy,
which decides what is sent. While /system_mode is "manipulating/grasping", each new hand frame maps
grab_strength to the finger position request (rPRA=rPRB=rPRC = f_P) and the grab speed to the
finger speed (rSPx = f_S) on /SModelRobotOutput, with rACT=1, rGTO=1 and the configured force.
Nothing is published in other modes, while the hand is lost or invalid, or while the software stop
(/teleop/software_stop, std_msgs/Bool, latched until false) is engaged: the gripper holds its last
command (an object is never dropped by a tracking loss, and a stop never opens it).

Console gripper commands (/teleop/gripper_command, std_msgs/String): "activate" and "reset" are
always sent; "open" / "close" only when the hand is not driving the gripper (grasp_policy);
refused ones give the event "gripper_command_ignored" or "gripper_command_unknown".

Sub: /leap_motion_input (hand_teleop_msgs/Human_Orion), /system_mode (std_msgs/String),
     /teleop/software_stop (std_msgs/Bool), /teleop/gripper_command (std_msgs/String).
Pub: /SModelRobotOutput (hand_teleop_msgs/SModel_robot_output), ~status (hand_teleop_msgs/GraspStatus).
"""

import sys
import threading
import time
from collections import deque

import rospy
from std_msgs.msg import Bool, String

from hand_teleop_common import node_runner
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_common.vocabulary import HAND_TOPIC, MANIPULATING, SOFTWARE_STOP_TOPIC, SYSTEM_MODE_TOPIC
from hand_teleop_control import control_params as cp
from hand_teleop_control.control_laws import GraspController
from hand_teleop_control.grasp_policy import GRIPPER_COMMANDS, GraspPolicy
from hand_teleop_control.hand_mapping import hand_of
from hand_teleop_msgs.msg import EventCount, GraspStatus, Human_Orion, SModel_robot_output


class GraspingNode:
    def __init__(self):
        ns = load_private_params(cp.grasp_param_specs())
        try:
            cfg = cp.grasp_config_from(ns)
        except ValueError as e:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), e)
            sys.exit(1)
        self.ns = ns
        self.policy = GraspPolicy(GraspController(cfg), ns.hand_timeout, ns.command_speed)
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self._hand = None
        self._mode = ''
        self._stop = False  # software stop engaged (latched until a false arrives)
        self._commands = deque(maxlen=10)
        self.pub = rospy.Publisher('/SModelRobotOutput', SModel_robot_output, queue_size=1, tcp_nodelay=True)
        self.status_pub = rospy.Publisher('~status', GraspStatus, queue_size=1)
        rospy.Subscriber(HAND_TOPIC, Human_Orion, self._on_hand, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(SYSTEM_MODE_TOPIC, String, self._on_mode, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(SOFTWARE_STOP_TOPIC, Bool, self._on_stop, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber('/teleop/gripper_command', String, self._on_command, queue_size=10)

    def _on_hand(self, msg):
        with self.lock:
            self._hand = (msg, time.monotonic())
        self.wake.set()

    def _on_mode(self, msg):
        with self.lock:
            self._mode = msg.data
        self.wake.set()

    def _on_stop(self, msg):
        with self.lock:
            self._stop = bool(msg.data)
        self.wake.set()

    def _on_command(self, msg):
        with self.lock:
            self._commands.append(msg.data)
        self.wake.set()

    def spin(self, stop):
        next_status = time.monotonic()
        while node_runner.running(stop):
            self.wake.wait(0.1)
            self.wake.clear()
            with self.lock:
                hand, self._hand = self._hand, None
                mode, stopped = self._mode, self._stop
                commands = list(self._commands)
                self._commands.clear()
            now = time.monotonic()
            if hand is not None:
                try:
                    self._handle(hand, mode, stopped)
                except Exception as e:  # bad input must not kill the node; the gripper holds
                    rospy.logerr_throttle(1.0, 'grasping_node: dropped a frame: %r' % (e,))
                    self.policy.count('internal_error')
            for c in commands:
                try:
                    self._gripper_command(c, mode, stopped, now)
                except Exception as e:
                    rospy.logerr_throttle(1.0, 'grasping_node: dropped a gripper command: %r' % (e,))
                    self.policy.count('internal_error')
                next_status = now  # report the outcome at once
            if now >= next_status:
                next_status = now + 1.0
                self.status_pub.publish(self._status(mode, stopped, now))

    def _status(self, mode, stopped, now):
        p = self.policy
        msg = GraspStatus(
            mode=mode,
            active=mode == MANIPULATING and not stopped,
            software_stop=stopped,
            hand_driving=p.hand_driving(mode, stopped, now),
        )
        msg.header.stamp = rospy.Time.now()
        if p.last_command is not None:
            msg.hand_commanded = True
            msg.last_position, msg.last_speed, msg.last_force = (p.last_command[k] for k in ('rPRA', 'rSPA', 'rFRA'))
        g = p.last_gripper_command
        if g is not None:
            msg.last_gripper_command, msg.last_gripper_command_accepted = g.command, g.accepted
            msg.last_gripper_command_reason = g.reason
        msg.events = [EventCount(name=k, count=n) for k, n in sorted(p.take_events().items())]
        return msg

    def _gripper_command(self, cmd, mode, stopped, now):
        regs = self.policy.on_command(cmd, mode, stopped, now)
        if regs is not None:
            self.pub.publish(SModel_robot_output(**regs))
            rospy.loginfo('grasping_node: gripper command %r sent', cmd)
        elif self.policy.last_gripper_command.reason == 'hand_driving':
            rospy.logwarn('grasping_node: gripper command %r ignored: the hand drives the gripper', cmd)
        else:
            rospy.logerr(
                'grasping_node: unknown gripper command %r (expected one of %s); nothing sent',
                cmd[:40] if isinstance(cmd, str) else cmd,
                ', '.join(GRIPPER_COMMANDS),
            )

    def _handle(self, hand, mode, stopped):
        msg, t_arr = hand
        h = hand_of(msg, self.ns.hand)
        regs = self.policy.on_hand(bool(h.is_present), h.grab_strength, msg.header.stamp.to_sec(), t_arr, mode, stopped)
        if regs is not None:
            self.pub.publish(SModel_robot_output(**regs))


if __name__ == '__main__':
    _stop = node_runner.init_node('grasping_node')
    try:
        GraspingNode().spin(_stop)
    finally:
        node_runner.shutdown()
