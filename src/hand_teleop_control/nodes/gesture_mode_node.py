#!/usr/bin/env python3
"""ROS-side mode selection from the hand shape, for set-ups without the Unity mode panel:
thumbs-up -> "reaching", open hand -> "manipulating/grasping" (hysteresis + hold time; see
hand_teleop_control.gestures for what Human_Orion allows and the limits; the per-frame rule is
hand_teleop_control.gesture_mode). Publishes /system_mode
(std_msgs/String, latched) only when the selected mode changes, so a Unity publisher of
/system_mode keeps working alongside.

Sub: /leap_motion_input (hand_teleop_msgs/Human_Orion).
Pub: /system_mode, ~status (hand_teleop_msgs/GestureStatus).
"""

import sys
import threading
import time

import rospy
from std_msgs.msg import String

from hand_teleop_common import node_runner
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_common.vocabulary import HAND_TOPIC, SYSTEM_MODE_TOPIC
from hand_teleop_control import control_params as cp
from hand_teleop_control.gesture_mode import GestureModeSelector
from hand_teleop_msgs.msg import GestureStatus, Human_Orion


class GestureModeNode:
    def __init__(self):
        ns = load_private_params(cp.gesture_param_specs())
        try:
            self.selector = GestureModeSelector(cp.gesture_config_from(ns), cp.mapping_from(ns), ns.hand)
        except ValueError as e:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), e)
            sys.exit(1)
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self._hand = None
        self.pub = rospy.Publisher(SYSTEM_MODE_TOPIC, String, queue_size=1, latch=True)
        self.status_pub = rospy.Publisher('~status', GestureStatus, queue_size=1)
        rospy.Subscriber(HAND_TOPIC, Human_Orion, self._on_hand, queue_size=1, tcp_nodelay=True)

    def _on_hand(self, msg):
        with self.lock:
            self._hand = (msg, time.monotonic())
        self.wake.set()

    def spin(self, stop):
        next_status = time.monotonic()
        while node_runner.running(stop):
            self.wake.wait(0.1)
            self.wake.clear()
            with self.lock:
                hand, self._hand = self._hand, None
            now = time.monotonic()
            if hand is not None:
                mode = self.selector.update(*hand)
                if mode is not None:
                    rospy.loginfo('%s: gesture -> mode %r', rospy.get_name(), mode)
                    self.pub.publish(String(data=mode))
            if now >= next_status:
                next_status = now + 0.2
                sel = self.selector
                msg = GestureStatus(mode=sel.mode or '', gesture=sel.gesture or '', last_reject=sel.last_reject)
                msg.header.stamp = rospy.Time.now()
                self.status_pub.publish(msg)


if __name__ == '__main__':
    _stop = node_runner.init_node('gesture_mode_node')
    try:
        GestureModeNode().spin(_stop)
    finally:
        node_runner.shutdown()
