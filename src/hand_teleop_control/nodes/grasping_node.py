#!/usr/bin/env python3
"""Grasping control (the paper's Algorithm 3): while /system_mode is "manipulating/grasping",
each new hand frame maps grab_strength to the finger position request (rPRA=rPRB=rPRC = f_P)
and the grab speed to the finger speed (rSPx = f_S) on /SModelRobotOutput, with rACT=1, rGTO=1
and the configured force. Nothing is published in other modes or while the hand is lost or
invalid, so the gripper holds its last command (an object is never dropped by a tracking loss).

Software stop (/teleop/software_stop, std_msgs/Bool, latched until false): hand frames give no
command, so the gripper holds where it is (it never opens: dropping the can is unsafe).

Console gripper commands (/teleop/gripper_command, std_msgs/String): "activate" (rACT=1, rGTO=1,
keeping the last position request) and "reset" (rACT=0) are always sent; "open" / "close"
(rPRx = 0 / position_max at command_speed) only when the hand is not driving the gripper, i.e. not
(mode "manipulating/grasping", no software stop and a present hand within hand_timeout);
otherwise they are ignored with the event "gripper_command_ignored". Anything else is logged as an
error and nothing is sent (event "gripper_command_unknown").

Sub: /leap_motion_input (hand_teleop_msgs/Human_Orion), /system_mode (std_msgs/String),
     /teleop/software_stop (std_msgs/Bool), /teleop/gripper_command (std_msgs/String).
Pub: /SModelRobotOutput (hand_teleop_msgs/SModel_robot_output), ~status (std_msgs/String, JSON:
     mode, active, software_stop, hand_driving, last_command, last_gripper_command, events).
"""
import json
import sys
import threading
import time
from collections import deque

import rospy
from hand_teleop_msgs.msg import Human_Orion, SModel_robot_output
from std_msgs.msg import Bool, String

from hand_teleop_control import control_params as cp
from hand_teleop_common import node_runner
from hand_teleop_common.vocabulary import HAND_TOPIC, MANIPULATING, SOFTWARE_STOP_TOPIC, SYSTEM_MODE_TOPIC
from hand_teleop_control.control_laws import GraspController
from hand_teleop_control.hand_mapping import hand_of
from hand_teleop_gripper.robotiq_registers import COMMAND_FIELDS
from hand_teleop_common.ros_params import load_private_params

GRIPPER_COMMANDS = ('activate', 'open', 'close', 'reset')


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
        self._stop = False            # software stop engaged (latched until a false arrives)
        self._commands = deque(maxlen=10)
        self._last_regs = None        # last register dict sent (activate keeps its position request)
        self._hand_seen = None        # (present, monotonic arrival) of the newest hand frame
        self._last_gripper_command = None
        self.counts = {}
        self.pub = rospy.Publisher('/SModelRobotOutput', SModel_robot_output, queue_size=1, tcp_nodelay=True)
        self.status_pub = rospy.Publisher('~status', String, queue_size=1)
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
                mode, stopped = self._mode, self._stop
                commands = list(self._commands)
                self._commands.clear()
            now = time.monotonic()
            if hand is not None:
                try:
                    last = self._handle(hand, mode, stopped)
                except Exception as e:       # bad input must not kill the node; the gripper holds
                    rospy.logerr_throttle(1.0, 'grasping_node: dropped a frame: %r' % (e,))
                    self._count('internal_error')
            for c in commands:
                try:
                    self._gripper_command(c, mode, stopped, now)
                except Exception as e:
                    rospy.logerr_throttle(1.0, 'grasping_node: dropped a gripper command: %r' % (e,))
                    self._count('internal_error')
                next_status = now            # report the outcome at once
            if now >= next_status:
                next_status = now + 1.0
                self.status_pub.publish(String(data=json.dumps(
                    {'mode': mode, 'active': mode == MANIPULATING and not stopped, 'software_stop': stopped,
                     'hand_driving': self._hand_driving(mode, stopped, now), 'last_command': last,
                     'last_gripper_command': self._last_gripper_command, 'events': self.counts})))
                self.counts = {}

    def _hand_driving(self, mode, stopped, now):
        """True when the operator's hand drives the gripper (console open/close are refused then)."""
        if mode != MANIPULATING or stopped or self._hand_seen is None:
            return False
        present, t_arr = self._hand_seen
        return present and now - t_arr <= self.ns.hand_timeout

    def _send(self, regs):
        self.pub.publish(SModel_robot_output(**regs))
        self._last_regs = dict(regs)

    def _gripper_command(self, cmd, mode, stopped, now):
        c = self.ctrl.cfg
        if cmd not in GRIPPER_COMMANDS:
            rospy.logerr('grasping_node: unknown gripper command %r (expected one of %s); nothing sent',
                         cmd[:40] if isinstance(cmd, str) else cmd, ', '.join(GRIPPER_COMMANDS))
            self._count('gripper_command_unknown')
            self._last_gripper_command = {'command': str(cmd)[:40], 'accepted': False, 'reason': 'unknown'}
            return
        if cmd in ('open', 'close') and self._hand_driving(mode, stopped, now):
            rospy.logwarn('grasping_node: gripper command %r ignored: the hand drives the gripper', cmd)
            self._count('gripper_command_ignored')
            self._last_gripper_command = {'command': cmd, 'accepted': False, 'reason': 'hand_driving'}
            return
        if cmd == 'reset':
            regs = {k: 0 for k in COMMAND_FIELDS}
        elif cmd == 'activate':
            regs = dict(self._last_regs) if self._last_regs and self._last_regs.get('rACT') == 1 else \
                dict({k: 0 for k in COMMAND_FIELDS}, rMOD=c.mode, rSPA=self.ns.command_speed,
                     rSPB=self.ns.command_speed, rSPC=self.ns.command_speed,
                     rFRA=c.force, rFRB=c.force, rFRC=c.force)
            regs.update(rACT=1, rGTO=1)
        else:
            pos = 0 if cmd == 'open' else c.position_max
            spd = self.ns.command_speed
            regs = dict({k: 0 for k in COMMAND_FIELDS}, rACT=1, rMOD=c.mode, rGTO=1,
                        rPRA=pos, rSPA=spd, rFRA=c.force, rPRB=pos, rSPB=spd, rFRB=c.force,
                        rPRC=pos, rSPC=spd, rFRC=c.force)
        self._send(regs)
        self.ctrl.reset()                # the next hand frame starts a new grab-speed estimate
        self._count('gripper_command_' + cmd)
        self._last_gripper_command = {'command': cmd, 'accepted': True, 'reason': ''}
        rospy.loginfo('grasping_node: gripper command %r sent', cmd)

    def _handle(self, hand, mode, stopped):
        msg, t_arr = hand
        h = hand_of(msg, self.ns.hand)
        prev_seen, self._hand_seen = self._hand_seen, (bool(h.is_present), t_arr)
        if prev_seen is not None and t_arr - prev_seen[1] > self.ctrl.cfg.max_frame_interval:
            # A gap in the stream (a replay seek may also move the stamps backwards, which the grab
            # speed estimate would take for reordered frames): start a new estimate.
            self.ctrl.reset()
        if mode != MANIPULATING or stopped:
            self.ctrl.reset()            # stopped: no command, the gripper holds where it is
            if stopped and mode == MANIPULATING:
                self._count('software_stop')
            return None
        if not h.is_present:
            self.ctrl.reset()
            self._count('hand_lost')
            return None
        stamp = msg.header.stamp.to_sec()
        regs = self.ctrl.registers(float(h.grab_strength), stamp if stamp > 0.0 else t_arr)
        if regs is None:
            self._count('invalid_hand')
            return None
        self._send(regs)
        self._count('commands')
        return {k: regs[k] for k in ('rPRA', 'rSPA', 'rFRA')}


if __name__ == '__main__':
    _stop = node_runner.init_node('grasping_node')
    try:
        GraspingNode().spin(_stop)
    finally:
        node_runner.shutdown()
