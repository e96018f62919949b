"""UR driver node (ROS adapter): /joint_speed -> URScript speedj on the realtime port (30003);
realtime packets -> /joint_states (125 Hz), ~tool_pose, ~robot_mode, ~safety_mode, ~connected.

The codec (ur_protocol), the socket client (ur_client), the send policy (ur_speed_command), the packet
decisions (realtime_state) and the parameters (driver_params) are ROS-free; this module only wires
them to topics. Realtime packets are published from the client's reader thread as they arrive (one
JointState per packet, never a repeated or stale one); the command loop runs in the main thread,
woken by each new /joint_speed message.
"""

import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory

from hand_teleop_common.ros_params import load_private_params
from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_ur_driver import realtime_state as rs
from hand_teleop_ur_driver import ur_protocol as up
from hand_teleop_ur_driver.driver_params import PARAMS, start_problems
from hand_teleop_ur_driver.ur_client import RealtimeClient, read_controller_version
from hand_teleop_ur_driver.ur_speed_command import (
    SpeedCommandError,
    SpeedjScheduler,
    SpeedLimits,
    command_from_trajectory,
    names_ignored,
)


class URDriverNode:
    def __init__(self):
        self.p = p = load_private_params(PARAMS)
        fatal, warnings = start_problems(p)
        for text in fatal:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), text)
        if fatal:
            raise SystemExit(1)
        for text in warnings:
            rospy.logwarn(text)
        self.limits = SpeedLimits(p.default_acceleration, p.max_acceleration, p.max_joint_speed)
        self.scheduler = SpeedjScheduler(1.0 / p.command_rate, p.speedj_time, p.command_timeout, p.stop_acceleration)
        self.joint_names = [p.joint_prefix + n for n in JOINT_NAMES]

        self.pub_js = rospy.Publisher('joint_states', JointState, queue_size=10)
        self.pub_pose = rospy.Publisher('~tool_pose', PoseStamped, queue_size=10)
        self.pub_mode = rospy.Publisher('~robot_mode', String, queue_size=1, latch=True)
        self.pub_safety = rospy.Publisher('~safety_mode', String, queue_size=1, latch=True)
        self.pub_connected = rospy.Publisher('~connected', Bool, queue_size=1, latch=True)
        self.pub_connected.publish(Bool(False))
        self.modes = rs.ModeLatch()
        self.gate = rs.PacketGate()
        self.stamps = rs.StrictlyIncreasingStamp()

        self._cond = threading.Condition()
        self._latest_msg = None
        self.sub = rospy.Subscriber(
            'joint_speed', JointTrajectory, self._on_joint_speed, queue_size=1, tcp_nodelay=True
        )

        if p.check_version:
            self._log_version()
        self.client = RealtimeClient(
            p.robot_ip,
            p.realtime_port,
            on_packet=self._on_packet,
            connect_timeout=p.connect_timeout,
            data_timeout=p.data_timeout,
            reconnect_min=p.reconnect_min,
            reconnect_max=p.reconnect_max,
            on_error=lambda text: rospy.logerr_throttle(2.0, text),
            on_connection=self._on_connection,
        )

    def _log_version(self):
        try:
            v = read_controller_version(self.p.robot_ip, self.p.primary_port, timeout=self.p.connect_timeout)
        except (OSError, ValueError) as e:
            rospy.logwarn(
                'could not read the controller version from %s:%d (%s); assuming 3.3+',
                self.p.robot_ip,
                self.p.primary_port,
                e,
            )
            return
        rospy.loginfo(
            'UR controller %s %d.%d.%d (build %d)', v['project_name'], v['major'], v['minor'], v['bugfix'], v['build']
        )
        if (v['major'], v['minor']) < (3, 3):
            rospy.logwarn(
                'controller software %d.%d < 3.3: speedj(qd, a, t) semantics may differ '
                '(reference §3.4); this driver always sends t',
                v['major'],
                v['minor'],
            )

    # -- ROS callbacks: store only ----------------------------------------------------------
    def _on_joint_speed(self, msg):
        with self._cond:
            self._latest_msg = msg
            self._cond.notify()

    # -- client callbacks (reader thread) -----------------------------------------------------
    def _on_connection(self, connected, text):
        if connected:  # losses are already logged by on_error
            rospy.loginfo('UR realtime: %s', text)
        self.pub_connected.publish(Bool(connected))
        if not connected:
            self.gate.reset()
            self._publish_mode('NO_CONNECTION', 'NO_CONNECTION')

    def _on_packet(self, pkt, t_recv):
        verdict = self.gate.classify(pkt)
        if verdict == rs.NOT_FINITE:
            rospy.logerr_throttle(2.0, 'UR realtime packet with NaN/inf joint or mode values dropped')
        if verdict != rs.NEW:
            return
        stamp = rospy.Time(0, self.stamps.next(rospy.Time.now().to_nsec(), time.monotonic() - t_recv))
        js = JointState()
        js.header.stamp = stamp
        js.name = self.joint_names
        js.position = pkt['q_actual']
        js.velocity = pkt['qd_actual']
        js.effort = pkt['i_actual']  # motor currents [A], as ur_modern_driver publishes
        self.pub_js.publish(js)
        (x, y, z), (qx, qy, qz, qw) = up.tool_vector_to_pose(pkt['tool_vector_actual'])
        ps = PoseStamped()
        ps.header.stamp = stamp
        ps.header.frame_id = self.p.base_frame
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        ps.pose.orientation.x, ps.pose.orientation.y = qx, qy
        ps.pose.orientation.z, ps.pose.orientation.w = qz, qw
        self.pub_pose.publish(ps)
        self._publish_mode(*rs.mode_names(pkt))

    def _publish_mode(self, mode, safety):
        new_mode, new_safety = self.modes.update(mode, safety)
        if new_mode is not None:
            self.pub_mode.publish(String(new_mode))
        if new_safety is not None:
            self.pub_safety.publish(String(new_safety))

    # -- command loop (main thread) ---------------------------------------------------------
    def _take_message(self):
        msg, self._latest_msg = self._latest_msg, None
        return msg

    def _to_command(self, msg):
        cmd = command_from_trajectory(msg.points, self.limits)
        if names_ignored(msg.joint_names, self.joint_names):
            rospy.logwarn_throttle(
                5.0,
                '/joint_speed joint_names %s ignored: velocities are taken in the '
                'order %s (ur_modern_driver semantics)',
                list(msg.joint_names),
                list(JOINT_NAMES),
            )
        if cmd.scaled:
            rospy.logwarn_throttle(
                2.0, '/joint_speed above max_joint_speed %.3f rad/s: scaled down', self.p.max_joint_speed
            )
        return cmd

    def spin(self):
        self.client.start()
        rospy.loginfo(
            'UR driver: realtime %s:%d, speedj t = %.3f s at %.0f Hz',
            self.p.robot_ip,
            self.p.realtime_port,
            self.p.speedj_time,
            self.p.command_rate,
        )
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
