"""ROS adapter shared by reaching_node and manipulating_node (thin: the law is in control_laws).

Subscribes /leap_motion_input (hand_teleop_msgs/Human_Orion), /system_mode (std_msgs/String),
/joint_states (sensor_msgs/JointState); publishes /joint_speed_temp
(trajectory_msgs/JointTrajectory) only while its mode is active (plus a ramp to rest when the
mode becomes "no arm mode"), and ~status (hand_teleop_msgs/ArmStatus).

Stale hand input (docs/STOP_CHAIN.md): older than hand_timeout, the law ramps the arm down at a_max
and keeps the motion, so a late frame continues it; older than hand_stop_timeout with the arm still
commanded to move, the node sends zero speed at once with stop_acceleration (controller-side
braking) until a fresh frame arrives, from which the law starts again from rest. Not right after
this node's own oversleep (a frozen machine): the publishers get one period to catch up first.

Software stop (/teleop/software_stop, std_msgs/Bool): true engages it, latched until a false
arrives. While engaged the law sees "no arm mode" (ramp to rest at a_max, then silence); on
release it re-activates from the measured joint speed like a mode switch (the hand re-anchors).

Callbacks only store the input and wake the loop. Hand frames are queued, not overwritten: a
loaded machine or rosbridge delivers them in bursts, and the control law needs every frame of a
burst (positions are differenced frame to frame; skipping frames of a burst makes a > 0.1 s
stamp gap, which the law treats as a tracking gap and re-anchors, losing that hand motion). The
loop feeds all queued frames in order, then computes at once when a new hand frame (or mode)
arrives, and otherwise every 1/rate s (125 Hz), which covers the gaps between frames and the
stale-input checks. Command header.stamp = ROS time at which the newest hand frame it is based on
arrived (so downstream can see the input age); header.stamp +
points[0].time_from_start = the command time (ROS time of the control cycle that computed it),
the time base on which the acceleration limit holds from command to command.

The node also listens to /joint_speed (what the regulator sends the arm) so that its rate limiter
starts from the stream's previous command: after a hand-over, the other node's last command;
after the regulator's stop zeros, the speed that braking has reached (control_laws).
"""

import os
import sys
import threading
import time
from collections import deque

import numpy as np
import rospy
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from hand_teleop_common import node_runner, realtime
from hand_teleop_common.ros_params import load_private_params
from hand_teleop_common.vocabulary import (
    HAND_TOPIC,
    JOINT_STATES_TOPIC,
    REACHING,
    SOFTWARE_STOP_TOPIC,
    SYSTEM_MODE_TOPIC,
)
from hand_teleop_control import control_params as cp
from hand_teleop_control.control_laws import ArmController
from hand_teleop_control.hand_pipeline import HandPipeline, feed_frame
from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_msgs.msg import ArmStatus, EventCount, Human_Orion


def set_fifo_priority(priority):
    """Put every thread of this process under SCHED_FIFO at `priority` (1..99; 0 = leave as is).
    Returns the number of threads changed. Needs CAP_SYS_NICE."""
    return realtime.set_fifo(os.getpid(), priority) if priority > 0 else 0


STOPPED = 'software_stop'  # the mode the law is given while the software stop is engaged (no arm mode)
HAND_QUEUE = 50  # hand frames buffered between callback and loop (a 0.5 s burst at 100 Hz)


class JointStateReader:
    """Picks the six UR5 joints (by name) out of a JointState; None if they are missing/non-finite."""

    def __init__(self):
        self._names = None
        self._idx = None

    def read(self, msg):
        if msg.name != self._names:
            self._names = list(msg.name)
            try:
                self._idx = [self._names.index(n) for n in JOINT_NAMES]
            except ValueError:
                self._idx = None
        if self._idx is None or len(msg.position) != len(msg.name):
            return None, None
        q = np.array([msg.position[i] for i in self._idx], dtype=float)
        if not np.all(np.isfinite(q)):
            return None, None
        qd = None
        if len(msg.velocity) == len(msg.name):
            qd = np.array([msg.velocity[i] for i in self._idx], dtype=float)
        return q, qd


class ArmNode:
    def __init__(self, law):
        self.law = law
        ns = load_private_params(cp.arm_param_specs(law))
        try:
            self.cfg = cp.arm_config_from(ns, law)
            mapping = cp.mapping_from(ns, ns.motion_scale)
            fpp, frp = cp.filter_params_from(ns)
        except ValueError as e:
            rospy.logfatal('%s: refusing to start: %s', rospy.get_name(), e)
            sys.exit(1)
        self.ns = ns
        self.ctrl = ArmController(self.cfg)
        self.pipeline = HandPipeline(ns.hand, mapping, fpp, frp)
        self.joints = JointStateReader()
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self._hands = deque(maxlen=HAND_QUEUE)  # (msg, monotonic arrival, ROS time arrival)
        self._mode = ''
        self._stop = False  # software stop engaged (latched until a false arrives)
        self._js = None  # (q, qd, monotonic arrival) of the newest valid joint_states
        self._stream = deque(maxlen=64)  # (velocities, monotonic command time, acceleration) of /joint_speed
        # ROS (wall) time = monotonic + offset: one clock for command times, stamps and the limiter
        self._ros_offset = rospy.Time.now().to_sec() - time.monotonic()
        self._bad_js = 0  # joint_states without the six UR5 joints / non-finite
        self._hand_stamp = rospy.Time(0)
        self.latencies = deque(maxlen=2000)
        self.breakdown = deque(maxlen=2000)  # (wake, compute, publish) s per frame
        self.events = {}
        self.pub = rospy.Publisher('/joint_speed_temp', JointTrajectory, queue_size=1, tcp_nodelay=True)
        self.status_pub = rospy.Publisher('~status', ArmStatus, queue_size=1)
        rospy.Subscriber(HAND_TOPIC, Human_Orion, self._on_hand, queue_size=HAND_QUEUE, tcp_nodelay=True)
        rospy.Subscriber(SYSTEM_MODE_TOPIC, String, self._on_mode, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(JOINT_STATES_TOPIC, JointState, self._on_joints, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber(SOFTWARE_STOP_TOPIC, Bool, self._on_stop, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber('/joint_speed', JointTrajectory, self._on_command, queue_size=64, tcp_nodelay=True)
        rospy.loginfo('%s: %s control on the %s hand, %.0f Hz tick', rospy.get_name(), law, ns.hand, ns.rate)

    # -- callbacks: store + wake ----------------------------------------------------------------
    def _ros_time(self, t_mono):
        return rospy.Time.from_sec(t_mono + self._ros_offset)

    def _on_hand(self, msg):
        t = time.monotonic()
        with self.lock:
            self._hands.append((msg, t, self._ros_time(t)))
        self.wake.set()

    def _on_command(self, msg):
        if not msg.points:
            return
        p = msg.points[0]
        t = (msg.header.stamp + p.time_from_start).to_sec() - self._ros_offset
        with self.lock:
            self._stream.append((p.velocities, t, max(p.accelerations) if p.accelerations else 0.0))

    def _on_mode(self, msg):
        with self.lock:
            self._mode = msg.data
        self.wake.set()

    def _on_stop(self, msg):
        with self.lock:
            self._stop = bool(msg.data)
        self.wake.set()

    def _on_joints(self, msg):
        # Picking the six joints out by name here keeps that work off the hand -> command path.
        t = time.monotonic()
        q, qd = self.joints.read(msg)
        with self.lock:
            if q is None:
                self._bad_js += 1
            else:
                self._js = (q, qd, t)

    # -- loop -----------------------------------------------------------------------------------
    def spin(self, stop):
        dt = self.cfg.dt
        next_tick = time.monotonic()
        next_status = time.monotonic()
        next_fifo = time.monotonic()
        last_mode = None
        last_stop = False
        last_now = None
        hard_stop = False  # braking a dead hand input (hand_stop_timeout) until a fresh frame
        q = qd = None
        q_time = None
        while node_runner.running(stop):
            wait = next_tick - time.monotonic()
            if wait > 0.0:
                self.wake.wait(min(wait, 0.1))
            self.wake.clear()
            with self.lock:
                hands = list(self._hands)
                self._hands.clear()
                hand = hands[-1] if hands else None
                stream = list(self._stream)
                self._stream.clear()
                mode, js, stopped = self._mode, self._js, self._stop
                bad_js, self._bad_js = self._bad_js, 0
            now = time.monotonic()
            if js is not None:
                q, qd, q_time = js
            if bad_js:
                self.events['bad_joint_states'] = self.events.get('bad_joint_states', 0) + bad_js
            law_mode = STOPPED if stopped else mode
            if stopped != last_stop:
                last_stop = stopped
                next_status = now  # report the stop state at once
                rospy.loginfo('%s: software stop %s', rospy.get_name(), 'engaged' if stopped else 'released')
            if hand is None and law_mode == last_mode and now < next_tick:
                continue
            last_mode = law_mode
            for v, t_cmd, acc in stream:
                self.ctrl.observe_command(v, t_cmd, acc)
            try:
                for msg, t_arr, ros_arr in hands:  # a burst: every frame, in order
                    t_wake = now
                    feed_frame(self.pipeline, self.ctrl, msg, t_arr)
                    self._hand_stamp = ros_arr
                cmd = self.ctrl.step(now, law_mode, q, q_time, qd)
            except Exception as e:  # never die with the arm moving: stop it and report
                rospy.logerr_throttle(1.0, '%s: internal error, stopping the arm: %r' % (rospy.get_name(), e))
                self._count('internal_error')
                cmd = self.ctrl.emergency_stop(now) if law_mode == self.law else None
            overslept = last_now is not None and now - last_now > 2.0 * dt
            last_now = now
            hard_stop = hard_stop and not hands and law_mode == self.law
            age = None if self.ctrl.last_frame_arrival is None else now - self.ctrl.last_frame_arrival
            if (
                cmd is not None
                and law_mode == self.law
                and age is not None
                and age > self.ns.hand_stop_timeout
                and not overslept
                and np.any(cmd.velocities)
            ):
                cmd = self.ctrl.hard_stop(now)
                hard_stop = True
                rospy.logwarn_throttle(
                    1.0,
                    '%s: hand input %.0f ms old: stopping the arm at %.0f rad/s^2'
                    % (rospy.get_name(), 1e3 * age, self.ns.stop_acceleration),
                )
            next_tick = now + dt
            if cmd is not None:
                t_pub = time.monotonic()
                self._publish(cmd, now, self.ns.stop_acceleration if hard_stop else None)
                if cmd.new_frame and cmd.hand_arrival is not None:
                    t_done = time.monotonic()
                    self.latencies.append(t_done - cmd.hand_arrival)
                    if hand is not None:
                        t_arr = hand[1]
                        self.breakdown.append((t_wake - t_arr, t_pub - t_wake, t_done - t_pub))
                for e in cmd.events:
                    self._count(e)
            if now >= next_status:
                next_status = now + 1.0 / self.ns.status_rate
                self._publish_status(now, mode, q_time, stopped)
            if self.ns.sched_fifo_priority > 0 and now >= next_fifo:
                # rospy starts a thread per connection; catch those too (they inherit afterwards).
                next_fifo = now + 2.0
                set_fifo_priority(self.ns.sched_fifo_priority)
        if self.ctrl.active and np.any(self.ctrl.qd_prev != 0.0):
            # Going down while commanding: leave a stop behind (speedj decelerates at speedj_acceleration).
            now = time.monotonic()
            self._publish(self.ctrl.emergency_stop(now), now)

    def _count(self, ev):
        self.events[ev] = self.events.get(ev, 0) + 1

    def _publish(self, cmd, now, acceleration=None):
        """Publish cmd, computed in the control cycle at monotonic time `now` (its command time).
        acceleration: speedj a of a controller-side stop instead of max(a_max, speedj_acceleration)."""
        if acceleration is None:
            acceleration = max(cmd.acceleration, self.ns.speedj_acceleration)
        t_cmd = self._ros_time(now)
        msg = JointTrajectory()
        msg.header.stamp = self._hand_stamp if self._hand_stamp != rospy.Time(0) else t_cmd
        msg.joint_names = list(JOINT_NAMES)
        msg.points.append(
            JointTrajectoryPoint(
                positions=cmd.positions.tolist(),
                velocities=cmd.velocities.tolist(),
                accelerations=[acceleration] * 6,
                time_from_start=t_cmd - msg.header.stamp,
            )
        )
        self.pub.publish(msg)

    def _publish_status(self, now, mode, q_time, stopped=False):
        c = self.ctrl
        lat = sorted(self.latencies)
        self.latencies.clear()
        msg = ArmStatus(
            law=self.law,
            mode=mode,
            software_stop=stopped,
            active=c.active,
            stopping=c.stopping,
            hand_present=c.present,
            clutch_engaged=c.engaged if self.law == REACHING else c.present,
            input_age=-1.0 if c.last_frame_arrival is None else now - c.last_frame_arrival,
            joint_state_age=-1.0 if q_time is None else now - q_time,
            last_reject=c.last_reject or '',
            events=event_counts(self.events),
            totals=event_counts(c.counters),
            latency_n=len(lat),
            latency_p50_ms=-1.0,
            latency_p99_ms=-1.0,
            latency_max_ms=-1.0,
            latency_parts_p50_ms=[-1.0] * 3,
        )
        msg.header.stamp = rospy.Time.now()
        if lat:
            msg.latency_p50_ms = 1e3 * lat[len(lat) // 2]
            msg.latency_p99_ms = 1e3 * lat[min(len(lat) - 1, int(0.99 * len(lat)))]
            msg.latency_max_ms = 1e3 * lat[-1]
        if self.breakdown:
            # wake, compute, publish
            msg.latency_parts_p50_ms = (1e3 * np.median(np.array(self.breakdown), axis=0)).tolist()
            self.breakdown.clear()
        self.events = {}
        self.status_pub.publish(msg)


def event_counts(counts):
    """{name: count} -> EventCount[] sorted by name."""
    return [EventCount(name=k, count=n) for k, n in sorted(counts.items())]


def main(law, name):
    stop = node_runner.init_node(name)
    try:
        ArmNode(law).spin(stop)
    finally:
        node_runner.shutdown()
