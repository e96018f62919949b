#!/usr/bin/env python3
"""Robotiq 3-finger gripper driver node (ROS adapter): /SModelRobotOutput -> Modbus TCP FC16
writes; FC04 status reads -> /SModelRobotInput.

Rate: status is read at `status_rate` (default 50 Hz). The gripper's TCP register interface
updates at 100 Hz (commands must be >= 10 ms apart, RQman14 p.75); the original node's ~10 Hz loop
added up to 100 ms of latency to every grasp. 50 Hz leaves room for one read and one write per
cycle (each a TCP round trip) inside the 100 Hz register cycle while adding at most 20 ms.
A new command is written as soon as it arrives, but never sooner than `min_command_interval`
after the previous write.

Nothing is written before the first /SModelRobotOutput message arrives, so starting the node
does not reset an already-activated gripper (ros-industrial-attic/robotiq#7). After a reconnect
the last command is written again.
"""
import threading
import time

import rospy

from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rq
from hand_teleop_gripper.gripper_client import GripperConnectionError, RobotiqGripperClient
from hand_teleop_common.params import Param
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_msgs.msg import SModel_robot_input, SModel_robot_output

PARAMS = [
    Param('gripper_ip', str, '127.0.0.1', '', 'gripper (or simulator) host name or IP',
          check=lambda v: None if v.strip() else 'must not be empty'),
    Param('gripper_port', int, rq.DEFAULT_PORT, '', 'Modbus TCP port', min=1, max=65535),
    Param('unit_id', int, rq.DEFAULT_UNIT_ID, '', 'Modbus unit id (the 3F uses 2)', min=0, max=255),
    Param('status_rate', float, 50.0, 'Hz', 'status read/publish rate', min=1.0, max=100.0),
    Param('min_command_interval', float, 0.01, 's', 'minimum time between two command writes',
          min=0.0, max=1.0),
    Param('timeout', float, 0.1, 's', 'reply timeout of one Modbus request', min=0.005, max=5.0),
    Param('connect_timeout', float, 1.0, 's', 'TCP connect timeout', min=0.01, max=30.0),
    Param('reconnect_min', float, 0.1, 's', 'first reconnect delay (doubles up to reconnect_max)', min=0.01, max=60.0),
    Param('reconnect_max', float, 2.0, 's', 'longest reconnect delay', min=0.01, max=60.0),
]


def status_to_msg(status):
    msg = SModel_robot_input()
    for name in rq.STATUS_FIELDS:
        setattr(msg, name, status[name])
    return msg


def msg_to_command(msg):
    return {name: int(getattr(msg, name)) for name in rq.COMMAND_FIELDS}


class GripperDriverNode:
    def __init__(self):
        self.p = p = load_private_params(PARAMS)
        if p.reconnect_min > p.reconnect_max:
            rospy.logfatal('%s: refusing to start: parameter reconnect_min must be <= reconnect_max',
                           rospy.get_name())
            raise SystemExit(1)
        self.client = RobotiqGripperClient(p.gripper_ip, p.gripper_port, unit_id=p.unit_id, timeout=p.timeout,
                                           connect_timeout=p.connect_timeout, reconnect_min=p.reconnect_min,
                                           reconnect_max=p.reconnect_max)
        self.pub = rospy.Publisher('SModelRobotInput', SModel_robot_input, queue_size=1)
        self._cond = threading.Condition()
        self._latest = None          # newest message not yet written
        self._last_written = None    # command dict last written successfully
        self._last_write_time = -1e9
        self._write_blocked_until = 0.0   # after a connection error, retry on the next status tick
        self._resend = False
        self._connects_seen = 0
        self.sub = rospy.Subscriber('SModelRobotOutput', SModel_robot_output, self._on_command, queue_size=1,
                                    tcp_nodelay=True)

    def _on_command(self, msg):
        with self._cond:
            self._latest = msg
            self._cond.notify()

    def _write_pending(self, now):
        with self._cond:
            msg, self._latest = self._latest, None
        if msg is not None:
            cmd = msg_to_command(msg)
            clamped = rq.clamp_command(cmd)
            if clamped != cmd:
                rospy.logwarn_throttle(2.0, 'SModelRobotOutput out of range, clamped: %s',
                                       {k: cmd[k] for k in cmd if cmd[k] != clamped[k]})
        elif self._resend:
            clamped = self._last_written
        else:
            return
        try:
            self.client.write_command(clamped)
        except GripperConnectionError as e:
            rospy.logerr_throttle(2.0, 'gripper command not written: %s', e)
            self._write_blocked_until = now + 1.0 / self.p.status_rate
            with self._cond:               # keep it: written after the reconnect
                if self._latest is None and msg is not None:
                    self._latest = msg
            return
        except mb.ModbusError as e:
            rospy.logerr_throttle(2.0, 'gripper rejected the command: %s', e)
            return
        self._resend = False
        self._last_written = clamped
        self._last_write_time = now

    def _read_status(self):
        try:
            status = self.client.read_status()
        except GripperConnectionError as e:
            rospy.logerr_throttle(2.0, 'gripper status not read: %s', e)
            return
        except mb.ModbusError as e:
            rospy.logerr_throttle(2.0, 'gripper status reply rejected: %s', e)
            return
        if self.client.connects != self._connects_seen:
            if self._connects_seen:
                rospy.loginfo('gripper %s:%d reconnected', self.p.gripper_ip, self.p.gripper_port)
            else:
                rospy.loginfo('gripper %s:%d connected', self.p.gripper_ip, self.p.gripper_port)
            self._connects_seen = self.client.connects
            self._resend = self._last_written is not None
        self.pub.publish(status_to_msg(status))

    def spin(self):
        period = 1.0 / self.p.status_rate
        next_read = time.monotonic()
        rospy.loginfo('gripper driver: %s:%d unit %d, status at %.0f Hz', self.p.gripper_ip, self.p.gripper_port,
                      self.p.unit_id, self.p.status_rate)
        while not rospy.is_shutdown():
            now = time.monotonic()
            write_at = max(self._last_write_time + self.p.min_command_interval, self._write_blocked_until)
            with self._cond:
                pending = self._latest is not None or self._resend
                wake = min(next_read, max(now, write_at)) if pending else next_read
                if wake > now and not (pending and now >= write_at):
                    self._cond.wait(wake - now)
            now = time.monotonic()
            if now >= max(self._last_write_time + self.p.min_command_interval, self._write_blocked_until):
                self._write_pending(now)
            if now >= next_read:
                self._read_status()
                next_read += period
                if next_read < time.monotonic():        # fell behind (timeouts): don't burst
                    next_read = time.monotonic() + period
        self.client.close()


def main():
    rospy.init_node('gripper_driver')
    GripperDriverNode().spin()


if __name__ == '__main__':
    main()
