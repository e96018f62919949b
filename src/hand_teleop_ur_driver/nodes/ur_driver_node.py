#!/usr/bin/env python3
"""UR driver node (ROS adapter): /joint_speed -> URScript speedj on the realtime port (30003);
realtime packets -> /joint_states (125 Hz), ~tool_pose, ~robot_mode, ~safety_mode, ~connected.

The codec (ur_protocol), the socket client (ur_client) and the send policy (ur_speed_command) are
ROS-free; this file only wires them to topics. Realtime packets are published from the client's
reader thread as they arrive (one JointState per packet, never a repeated or stale one); the
command loop runs in the main thread, woken by each new /joint_speed message.
"""
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory

from hand_teleop_ur_driver import ur_protocol as up
from hand_teleop_common.params import Param
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_ur_driver.ur_client import RealtimeClient, read_controller_version
from hand_teleop_common.vocabulary import JOINT_NAMES
from hand_teleop_ur_driver.ur_speed_command import SpeedCommandError, SpeedjScheduler, SpeedLimits, command_from_point


def _nonempty(v):
    return None if v.strip() else 'must not be empty'


PARAMS = [
    Param('robot_ip', str, '127.0.0.1', '', 'UR controller (or simulator) host name or IP', check=_nonempty),
    Param('realtime_port', int, 30003, '', 'realtime interface TCP port', min=1, max=65535),
    Param('primary_port', int, 30001, '', 'primary interface port, used once at start to log the software version',
          min=1, max=65535),
    Param('check_version', bool, True, '', 'read the version message from primary_port at start (warning only)'),
    Param('command_rate', float, 125.0, 'Hz', 'speedj (re)send rate while /joint_speed is fresh', min=1.0, max=500.0),
    Param('speedj_time', float, 0.02, 's', 'speedj t: the arm brakes if no new command comes within t',
          min=0.008, max=0.2),
    Param('command_timeout', float, 0.02, 's', 'a /joint_speed older than this is no longer repeated; stopj is sent',
          min=0.008, max=2.0),
    Param('default_acceleration', float, 10.0, 'rad/s^2', 'speedj a when points[0].accelerations is empty',
          min=0.01, max=100.0),
    Param('max_acceleration', float, 40.0, 'rad/s^2', 'upper clamp of speedj a', min=0.01, max=100.0),
    Param('max_joint_speed', float, math.pi, 'rad/s', 'joint speed limit; faster vectors are scaled down',
          min=0.01, max=3.2),
    Param('stop_acceleration', float, 40.0, 'rad/s^2', 'stopj a when input goes stale and at shutdown',
          min=0.1, max=100.0),
    Param('connect_timeout', float, 1.0, 's', 'TCP connect timeout', min=0.01, max=30.0),
    Param('data_timeout', float, 0.5, 's', 'no realtime packet for this long -> reconnect', min=0.02, max=30.0),
    Param('reconnect_min', float, 0.1, 's', 'first reconnect delay (doubles up to reconnect_max)', min=0.01, max=60.0),
    Param('reconnect_max', float, 2.0, 's', 'longest reconnect delay', min=0.01, max=60.0),
    Param('joint_prefix', str, '', '', 'prefix of the joint names in /joint_states'),
    Param('base_frame', str, 'base', '', 'frame of ~tool_pose (ROS-I base = controller Base)', check=_nonempty),
]


class URDriverNode:
    def __init__(self):
        self.p = p = load_private_params(PARAMS)
        if p.speedj_time < 1.0 / p.command_rate:
            rospy.logfatal('%s: refusing to start: parameter speedj_time (%.4f s) must be >= 1/command_rate (%.4f s)',
                           rospy.get_name(), p.speedj_time, 1.0 / p.command_rate)
            raise SystemExit(1)
        if p.reconnect_min > p.reconnect_max:
            rospy.logfatal('%s: refusing to start: parameter reconnect_min must be <= reconnect_max',
                           rospy.get_name())
            raise SystemExit(1)
        if p.default_acceleration > p.max_acceleration:
            rospy.logwarn('default_acceleration %.2f > max_acceleration %.2f: it will be clamped',
                          p.default_acceleration, p.max_acceleration)
        self.limits = SpeedLimits(p.default_acceleration, p.max_acceleration, p.max_joint_speed)
        self.scheduler = SpeedjScheduler(1.0 / p.command_rate, p.speedj_time, p.command_timeout,
                                         p.stop_acceleration)
        self.joint_names = [p.joint_prefix + n for n in JOINT_NAMES]

        self.pub_js = rospy.Publisher('joint_states', JointState, queue_size=10)
        self.pub_pose = rospy.Publisher('~tool_pose', PoseStamped, queue_size=10)
        self.pub_mode = rospy.Publisher('~robot_mode', String, queue_size=1, latch=True)
        self.pub_safety = rospy.Publisher('~safety_mode', String, queue_size=1, latch=True)
        self.pub_connected = rospy.Publisher('~connected', Bool, queue_size=1, latch=True)
        self.pub_connected.publish(Bool(False))
        self._mode = self._safety = None
        self._last_time = None
        self._last_stamp = None

        self._cond = threading.Condition()
        self._latest_msg = None
        self.sub = rospy.Subscriber('joint_speed', JointTrajectory, self._on_joint_speed, queue_size=1,
                                    tcp_nodelay=True)

        if p.check_version:
            self._log_version()
        self.client = RealtimeClient(p.robot_ip, p.realtime_port, on_packet=self._on_packet,
                                     connect_timeout=p.connect_timeout, data_timeout=p.data_timeout,
                                     reconnect_min=p.reconnect_min, reconnect_max=p.reconnect_max,
                                     on_error=lambda text: rospy.logerr_throttle(2.0, text),
                                     on_connection=self._on_connection)

    def _log_version(self):
        try:
            v = read_controller_version(self.p.robot_ip, self.p.primary_port, timeout=self.p.connect_timeout)
        except (OSError, ValueError) as e:
            rospy.logwarn('could not read the controller version from %s:%d (%s); assuming 3.3+',
                          self.p.robot_ip, self.p.primary_port, e)
            return
        rospy.loginfo('UR controller %s %d.%d.%d (build %d)', v['project_name'], v['major'], v['minor'],
                      v['bugfix'], v['build'])
        if (v['major'], v['minor']) < (3, 3):
            rospy.logwarn('controller software %d.%d < 3.3: speedj(qd, a, t) semantics may differ '
                          '(reference §3.4); this driver always sends t', v['major'], v['minor'])

    # -- ROS callbacks: store only ----------------------------------------------------------
    def _on_joint_speed(self, msg):
        with self._cond:
            self._latest_msg = msg
            self._cond.notify()

    # -- client callbacks (reader thread) -----------------------------------------------------
    def _on_connection(self, connected, text):
        if connected:                            # losses are already logged by on_error
            rospy.loginfo('UR realtime: %s', text)
        self.pub_connected.publish(Bool(connected))
        if not connected:
            self._last_time = None
            self._publish_mode('NO_CONNECTION', 'NO_CONNECTION')

    def _on_packet(self, pkt, t_recv):
        if pkt['time'] == self._last_time:      # repeated packet: not new state
            return
        if not all(math.isfinite(v) for k in ('q_actual', 'qd_actual', 'i_actual', 'tool_vector_actual')
                   for v in pkt[k]) or not math.isfinite(pkt['robot_mode'] + pkt['safety_mode']):
            rospy.logerr_throttle(2.0, 'UR realtime packet with NaN/inf joint or mode values dropped')
            return
        self._last_time = pkt['time']
        # Stamp = ROS time of the socket read that completed the packet; kept strictly increasing
        # (two packets from one read, or clock sampling noise, must not go backwards).
        stamp = rospy.Time.now() - rospy.Duration.from_sec(max(0.0, time.monotonic() - t_recv))
        if self._last_stamp is not None and stamp <= self._last_stamp:
            stamp = self._last_stamp + rospy.Duration(0, 1000)
        self._last_stamp = stamp
        js = JointState()
        js.header.stamp = stamp
        js.name = self.joint_names
        js.position = pkt['q_actual']
        js.velocity = pkt['qd_actual']
        js.effort = pkt['i_actual']          # motor currents [A], as ur_modern_driver publishes
        self.pub_js.publish(js)
        (x, y, z), (qx, qy, qz, qw) = up.tool_vector_to_pose(pkt['tool_vector_actual'])
        ps = PoseStamped()
        ps.header.stamp = stamp
        ps.header.frame_id = self.p.base_frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        ps.pose.orientation.x, ps.pose.orientation.y = qx, qy
        ps.pose.orientation.z, ps.pose.orientation.w = qz, qw
        self.pub_pose.publish(ps)
        self._publish_mode(up.ROBOT_MODE_NAMES.get(int(pkt['robot_mode']), 'MODE_%g' % pkt['robot_mode']),
                           up.SAFETY_MODE_NAMES.get(int(pkt['safety_mode']), 'SAFETY_%g' % pkt['safety_mode']))

    def _publish_mode(self, mode, safety):
        if mode != self._mode:
            self._mode = mode
            self.pub_mode.publish(String(mode))
        if safety != self._safety:
            self._safety = safety
            self.pub_safety.publish(String(safety))

    # -- command loop (main thread) ---------------------------------------------------------
    def _take_message(self):
        msg, self._latest_msg = self._latest_msg, None
        return msg

    def _to_command(self, msg):
        if not msg.points:
            raise SpeedCommandError('JointTrajectory without points')
        pt = msg.points[0]
        cmd = command_from_point(pt.velocities, pt.accelerations, self.limits)
        if msg.joint_names and list(msg.joint_names) != self.joint_names and list(msg.joint_names) != list(JOINT_NAMES):
            rospy.logwarn_throttle(5.0, '/joint_speed joint_names %s ignored: velocities are taken in the '
                                   'order %s (ur_modern_driver semantics)', list(msg.joint_names), list(JOINT_NAMES))
        if cmd.scaled:
            rospy.logwarn_throttle(2.0, '/joint_speed above max_joint_speed %.3f rad/s: scaled down',
                                   self.p.max_joint_speed)
        return cmd

    def spin(self):
        self.client.start()
        rospy.loginfo('UR driver: realtime %s:%d, speedj t = %.3f s at %.0f Hz', self.p.robot_ip,
                      self.p.realtime_port, self.p.speedj_time, self.p.command_rate)
        try:
            while not rospy.is_shutdown():
                now = time.monotonic()
                with self._cond:
                    if self._latest_msg is None:
                        self._cond.wait(max(0.0, self.scheduler.next_deadline(now) - now))
                    msg = self._take_message()
                now = time.monotonic()
                if msg is not None:
                    try:
                        self.scheduler.new_command(self._to_command(msg), now)
                    except SpeedCommandError as e:
                        rospy.logwarn_throttle(2.0, '/joint_speed ignored: %s', e)
                line = self.scheduler.poll(now)
                if line is not None and not self.client.send_script(line):
                    rospy.logwarn_throttle(2.0, 'UR realtime not connected: command not sent')
        finally:
            self.client.send_script(self.scheduler.force_stop())
            self.client.stop()


def main():
    rospy.init_node('ur_driver')
    URDriverNode().spin()


if __name__ == '__main__':
    main()
