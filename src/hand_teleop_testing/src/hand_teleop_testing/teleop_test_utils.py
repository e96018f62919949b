"""Helpers for the control nodes' rostests: synthetic Human_Orion frames, an ideal simulated UR5
that integrates /joint_speed_temp and publishes /joint_states, and topic recorders."""

import threading
import time

import numpy as np
import rospy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from hand_teleop_common.vocabulary import HAND_TOPIC, JOINT_STATES_TOPIC, SYSTEM_MODE_TOPIC
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_msgs.msg import Human_Orion

Q0 = [0.0, -1.9, 1.9, -1.57, -1.57, 0.0]
A_MAX, DT = 3.0, 0.008  # config/arm.yaml: a_max, 1 / rate
STEP_MAX = A_MAX * DT + 0.01  # per-command speed change the law allows (+ round-off margin)


def fill_hand(h, pos, grab, normal=(0.0, -1.0, 0.0), direction=(0.0, 0.0, 1.0), pinch=0.0, present=True):
    """Fill a Hand_Orion in the Unity frame (default: palm down, fingers forward)."""
    h.is_present = present
    h.grab_strength = grab
    h.pinch_strength = pinch
    h.palm_center.x, h.palm_center.y, h.palm_center.z = pos
    h.palm_normal.x, h.palm_normal.y, h.palm_normal.z = normal
    h.palm_direction.x, h.palm_direction.y, h.palm_direction.z = direction
    h.palm_velocity = [0.0, 0.0, 0.0]
    h.confidence = 1.0


def human(left=None, right=None):
    """Human_Orion with the given hands: each a dict for fill_hand or None (not present)."""
    m = Human_Orion()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = 'Unity'
    for h, spec in ((m.left_hand, left), (m.right_hand, right)):
        if spec is None:
            fill_hand(h, (0.0, 0.0, 0.0), 0.0, present=False)
            h.palm_normal.y, h.palm_direction.z = 0.0, 0.0
        else:
            fill_hand(h, **spec)
    m.nr_of_hands = int(left is not None) + int(right is not None)
    return m


def left_hand(grab, x=0.0, y=0.2, z=0.0, **kw):
    """Human_Orion with only a left hand at Unity (x, y, z); kw as fill_hand."""
    return human(left=dict(pos=(x, y, z), grab=grab, **kw))


def fist(z, grab=1.0, x=0.0, y=0.2):
    """Left hand at Unity depth z, by default a closed fist (the reaching clutch engaged)."""
    return left_hand(grab, x=x, y=y, z=z)


class FakeArm:
    """Integrates the newest /joint_speed_temp velocities at 125 Hz and publishes /joint_states
    (names shuffled and an extra gripper joint, like a real cell)."""

    NAMES = [
        'elbow_joint',
        'finger_1_joint_1',
        'shoulder_lift_joint',
        'shoulder_pan_joint',
        'wrist_1_joint',
        'wrist_2_joint',
        'wrist_3_joint',
    ]

    def __init__(self, q0=Q0):
        self.lock = threading.Lock()
        self.q = np.array(q0, float)
        self.qd = np.zeros(6)
        # (monotonic receive time, velocities, positions, accelerations, joint names, publisher node,
        #  header.seq: rospy numbers each publisher's messages, so a dropped command shows as a gap,
        #  header.stamp s: ROS time at which the hand frame behind the command reached the node)
        self.commands = []
        self.publishing = True
        self.pub = rospy.Publisher(JOINT_STATES_TOPIC, JointState, queue_size=5)
        self.sub = rospy.Subscriber('/joint_speed_temp', JointTrajectory, self._on_cmd, tcp_nodelay=True)
        self._stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _on_cmd(self, msg):
        with self.lock:
            self.qd = np.array(msg.points[0].velocities, float)
            self.commands.append(
                (
                    time.monotonic(),
                    self.qd.copy(),
                    list(msg.points[0].positions),
                    list(msg.points[0].accelerations),
                    list(msg.joint_names),
                    msg._connection_header.get('callerid', ''),
                    msg.header.seq,
                    msg.header.stamp.to_sec(),
                )
            )

    def _run(self):
        t_prev = time.monotonic()
        while not self._stop and not rospy.is_shutdown():
            time.sleep(0.008)
            now = time.monotonic()
            with self.lock:
                if np.all(np.isfinite(self.qd)):
                    self.q = self.q + self.qd * (now - t_prev)
                q, qd = self.q.copy(), self.qd.copy()
            t_prev = now
            if self.publishing:
                byname = dict(zip(JOINT_NAMES, zip(q, qd)))
                byname['finger_1_joint_1'] = (0.0, 0.0)
                js = JointState(name=self.NAMES)
                js.header.stamp = rospy.Time.now()
                js.position = [byname[n][0] for n in self.NAMES]
                js.velocity = [byname[n][1] for n in self.NAMES]
                try:
                    self.pub.publish(js)
                except rospy.ROSException:
                    return  # shutting down

    def tool(self):
        with self.lock:
            return kin.forward(self.q)

    def since(self, t0):
        with self.lock:
            return [c for c in self.commands if c[0] >= t0]

    def stop(self):
        self._stop = True


class Recorder:
    def __init__(self, topic, cls):
        self.lock = threading.Lock()
        self.msgs = []
        self.sub = rospy.Subscriber(topic, cls, self._cb, tcp_nodelay=True)

    def _cb(self, msg):
        with self.lock:
            self.msgs.append((time.monotonic(), msg))

    def since(self, t0):
        with self.lock:
            return [m for t, m in self.msgs if t >= t0]


def wait_for(cond, timeout, period=0.02):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(period)
    return cond()


def wait_connected(what, *ends, ready=None, timeout=20.0, settle=0.5):
    """Wait until every publisher/subscriber in ends (or (end, n): at least n connections) is
    connected and ready() holds, then settle s; AssertionError naming `what` on timeout."""
    ends = [e if isinstance(e, tuple) else (e, 1) for e in ends]

    def up():
        return all(e.get_num_connections() >= n for e, n in ends) and (ready is None or ready())

    if not wait_for(up, timeout):
        raise AssertionError('%s did not connect' % what)
    time.sleep(settle)


def stream(pub, duration, frame_fn, rate=100.0):
    """Publish frame_fn(elapsed) -> Human_Orion at `rate` for `duration` s."""
    t0 = time.monotonic()
    n = 0
    while True:
        el = time.monotonic() - t0
        if el >= duration:
            break
        pub.publish(frame_fn(el))
        n += 1
        nxt = t0 + n / rate
        time.sleep(max(0.0, nxt - time.monotonic()))


def speed_steps(cmds):
    """Largest joint speed change between consecutive FakeArm commands, per command: a dropped
    command (header.seq gap) takes its share."""
    v = np.array([c[1] for c in cmds])
    return np.max(np.abs(np.diff(v, axis=0)), axis=1) / np.maximum(np.diff([c[6] for c in cmds]), 1)


def all_zero(cmds):
    """Every FakeArm command in cmds is a zero speed (true for none)."""
    return all(np.all(c[1] == 0.0) for c in cmds)


def rotvec_between(Ra, Rb):
    """Rotation vector (base_link) of Rb Ra^T."""
    from hand_teleop_kinematics import so3

    return so3.log(Rb @ Ra.T)


def status_of(recorder, t0):
    """The ~status messages (ArmStatus, GraspStatus, ...) a Recorder got since t0."""
    return recorder.since(t0)


def events_of(status):
    """{name: count} of a status message's events (EventCount[])."""
    return {e.name: e.count for e in status.events}


def hand_publisher():
    """/leap_motion_input, as Unity publishes it."""
    return rospy.Publisher(HAND_TOPIC, Human_Orion, queue_size=10, tcp_nodelay=True)


def mode_publisher():
    return rospy.Publisher(SYSTEM_MODE_TOPIC, String, queue_size=1, latch=True)


def set_mode(pub, mode, settle=0.0):
    """Publish /system_mode, then give the nodes settle s to take it."""
    pub.publish(String(data=mode))
    time.sleep(settle)
