"""Robotiq 3-finger gripper driver node (ROS adapter): /SModelRobotOutput -> Modbus TCP FC16
writes; FC04 status reads -> /SModelRobotInput.

Rate: status is read at `status_rate` (default 50 Hz). The gripper's TCP register interface
updates at 100 Hz (commands must be >= 10 ms apart, RQman14 p.75); the original node's ~10 Hz loop
added up to 100 ms of latency to every grasp. 50 Hz leaves room for one read and one write per
cycle (each a TCP round trip) inside the 100 Hz register cycle while adding at most 20 ms.
A new command is written as soon as it arrives, but never sooner than `min_command_interval`
after the previous write (the decisions are in command_writes, the parameters in gripper_params).

Nothing is written before the first /SModelRobotOutput message arrives, so starting the node
does not reset an already-activated gripper (ros-industrial-attic/robotiq#7). After a reconnect
the last command is written again.
"""

import threading
import time

import rospy

from hand_teleop_common.ros_params import load_private_params
from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rq
from hand_teleop_gripper.command_writes import CommandWrites, command_from_msg
from hand_teleop_gripper.gripper_client import GripperConnectionError, RobotiqGripperClient
from hand_teleop_gripper.gripper_params import PARAMS, start_problems
from hand_teleop_msgs.msg import SModel_robot_input, SModel_robot_output


def status_to_msg(status):
    msg = SModel_robot_input()
    for name in rq.STATUS_FIELDS:
        setattr(msg, name, status[name])
    return msg


class GripperDriverNode:
    def __init__(self):
        self.p = p = load_private_params(PARAMS)
        fatal = start_problems(p)
        for text in fatal:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), text)
        if fatal:
            raise SystemExit(1)
        self.client = RobotiqGripperClient(
            p.gripper_ip,
            p.gripper_port,
            unit_id=p.unit_id,
            timeout=p.timeout,
            connect_timeout=p.connect_timeout,
            reconnect_min=p.reconnect_min,
            reconnect_max=p.reconnect_max,
        )
        self.pub = rospy.Publisher('SModelRobotInput', SModel_robot_input, queue_size=1)
        self._cond = threading.Condition()
        self._latest = None  # newest message not yet written
        self.writes = CommandWrites(p.min_command_interval, 1.0 / p.status_rate)
        self.sub = rospy.Subscriber(
            'SModelRobotOutput', SModel_robot_output, self._on_command, queue_size=1, tcp_nodelay=True
        )

    def _on_command(self, msg):
        with self._cond:
            self._latest = msg
            self._cond.notify()

    def _write_pending(self, now):
        with self._cond:
            msg, self._latest = self._latest, None
        cmd, clamped_fields = self.writes.choose(None if msg is None else command_from_msg(msg))
        if clamped_fields:
            rospy.logwarn_throttle(2.0, 'SModelRobotOutput out of range, clamped: %s', clamped_fields)
        if cmd is None:
            return
        try:
            self.client.write_command(cmd)
        except GripperConnectionError as e:
            rospy.logerr_throttle(2.0, 'gripper command not written: %s', e)
            self.writes.write_failed(now)
            with self._cond:  # keep it: written after the reconnect
                if self._latest is None and msg is not None:
                    self._latest = msg
            return
        except mb.ModbusError as e:
            rospy.logerr_throttle(2.0, 'gripper rejected the command: %s', e)
            return
        self.writes.written(cmd, now)

    def _read_status(self):
        try:
            status = self.client.read_status()
        except GripperConnectionError as e:
            rospy.logerr_throttle(2.0, 'gripper status not read: %s', e)
            return
        except mb.ModbusError as e:
            rospy.logerr_throttle(2.0, 'gripper status reply rejected: %s', e)
            return
        event = self.writes.connection_seen(self.client.connects)
        if event is not None:
            rospy.loginfo('gripper %s:%d %s', self.p.gripper_ip, self.p.gripper_port, event)
        self.pub.publish(status_to_msg(status))

    def spin(self):
        period = 1.0 / self.p.status_rate
        next_read = time.monotonic()
        rospy.loginfo(
            'gripper driver: %s:%d unit %d, status at %.0f Hz',
            self.p.gripper_ip,
            self.p.gripper_port,
            self.p.unit_id,
            self.p.status_rate,
        )
        while not rospy.is_shutdown():
            now = time.monotonic()
            with self._cond:
                wait = self.writes.wait_time(now, next_read, self._latest is not None)
                if wait > 0.0:
                    self._cond.wait(wait)
            now = time.monotonic()
            if now >= self.writes.write_at():
                self._write_pending(now)
            if now >= next_read:
                self._read_status()
                next_read += period
                if next_read < time.monotonic():  # fell behind (timeouts): don't burst
                    next_read = time.monotonic() + period
        self.client.close()


def main():
    rospy.init_node('gripper_driver')
    GripperDriverNode().spin()
