"""ROS side of the system tests: ground-truth recorder, session player, waits and the limits
invariant checked on every run (imports rospy; the verdict arithmetic is in judge.py).

Ground truth comes from the simulator only (/sim/joint_states, /sim/tcp_pose, /sim/canister_pose,
/sim/place_target); times are the simulator's header stamps [s], and /sim/time maps them to
simulated time (judge.simulated_times). The command streams (/joint_speed_temp, /joint_speed) are
recorded on their command times (header.stamp + points[0].time_from_start) for the analyzer's limits
judgement (run_analysis.judge_limits).
"""

import os
import signal
import subprocess
import threading
import time

import judge
import numpy as np
import rospy
from geometry_msgs.msg import PointStamped, PoseStamped
from sensor_msgs.msg import JointState, TimeReference
from trajectory_msgs.msg import JointTrajectory

from hand_teleop_common import realtime
from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_msgs.msg import Human_Orion
from hand_teleop_sessions import run_analysis as ra

ARM_JOINTS = JOINT_NAMES
HERE = os.path.dirname(os.path.abspath(__file__))


def workspace_root():
    """Repository root (this file is src/hand_teleop_system_tests/system/systest_ros.py)."""
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))))


def reference_session():
    """The repository's reference session bag ($SYSTEST_REFERENCE_SESSION replaces it, for
    trying the tests against another bag by hand)."""
    if os.environ.get('SYSTEST_REFERENCE_SESSION'):
        return os.environ['SYSTEST_REFERENCE_SESSION']
    return os.path.join(workspace_root(), 'src', 'hand_teleop_sessions', 'sessions', 'reference_session.bag')


class TruthLog:
    """Records the simulator's ground truth (thread-safe appends from the subscriber threads)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.js_t, self.js_q, self.js_qd = [], [], []
        self.tcp_t, self.tcp_p, self.tcp_q = [], [], []
        self.can_t, self.can_p = [], []
        self.target = None
        self.simtime_t, self.simtime_ref = [], []  # /sim/time: truth stamp, simulated time [s]
        self.ctrl_stop_t = []  # /sim/controller_stop stamps [s]
        self.hand_t = []  # receive times of /leap_motion_input [s, ROS time]
        self.cmds = {'/joint_speed_temp': [], '/joint_speed': []}  # (t_cmd s, v, a, callerid, tfs ns)
        self._idx = None
        self._subs = [
            rospy.Subscriber('/sim/joint_states', JointState, self._on_js, queue_size=200, tcp_nodelay=True),
            rospy.Subscriber('/sim/tcp_pose', PoseStamped, self._on_tcp, queue_size=200, tcp_nodelay=True),
            rospy.Subscriber('/sim/canister_pose', PoseStamped, self._on_can, queue_size=200, tcp_nodelay=True),
            rospy.Subscriber('/sim/place_target', PointStamped, self._on_target, queue_size=1),
            rospy.Subscriber('/sim/time', TimeReference, self._on_time, queue_size=1000, tcp_nodelay=True),
            rospy.Subscriber('/sim/controller_stop', TimeReference, self._on_ctrl_stop, queue_size=100),
            rospy.Subscriber('/leap_motion_input', Human_Orion, self._on_hand, queue_size=50, tcp_nodelay=True),
        ] + [
            rospy.Subscriber(t, JointTrajectory, self._on_cmd, callback_args=t, queue_size=500, tcp_nodelay=True)
            for t in self.cmds
        ]

    def _on_cmd(self, m, topic):
        if not m.points or len(m.points[0].velocities) != 6:
            return
        p = m.points[0]
        src = (getattr(m, '_connection_header', None) or {}).get('callerid', '')
        row = (
            (m.header.stamp + p.time_from_start).to_sec(),
            tuple(p.velocities),
            max(p.accelerations) if p.accelerations else 100.0,
            src,
            p.time_from_start.to_nsec(),
        )
        with self.lock:
            self.cmds[topic].append(row)

    def _on_js(self, m):
        if self._idx is None:
            self._idx = [list(m.name).index(n) for n in ARM_JOINTS]
        q = [m.position[i] for i in self._idx]
        qd = [m.velocity[i] for i in self._idx]
        with self.lock:
            self.js_t.append(m.header.stamp.to_sec())
            self.js_q.append(q)
            self.js_qd.append(qd)

    def _on_tcp(self, m):
        p, o = m.pose.position, m.pose.orientation
        with self.lock:
            self.tcp_t.append(m.header.stamp.to_sec())
            self.tcp_p.append((p.x, p.y, p.z))
            self.tcp_q.append((o.x, o.y, o.z, o.w))

    def _on_can(self, m):
        p = m.pose.position
        with self.lock:
            self.can_t.append(m.header.stamp.to_sec())
            self.can_p.append((p.x, p.y, p.z))

    def _on_time(self, m):
        with self.lock:
            self.simtime_t.append(m.header.stamp.to_sec())
            self.simtime_ref.append(m.time_ref.to_sec())

    def _on_ctrl_stop(self, m):
        with self.lock:
            self.ctrl_stop_t.append(m.header.stamp.to_sec())

    def _on_target(self, m):
        self.target = (m.point.x, m.point.y, m.point.z)

    def _on_hand(self, _m):
        t = rospy.get_rostime().to_sec()
        with self.lock:
            self.hand_t.append(t)

    def arrays(self):
        """Snapshot as numpy arrays: dict of js_t, js_q, js_qd, tcp_t, tcp_p, tcp_q, can_t, can_p,
        simtime_t, simtime_ref, hand_t."""
        with self.lock:
            d = dict(
                js_t=np.array(self.js_t),
                js_q=np.array(self.js_q).reshape(-1, 6),
                js_qd=np.array(self.js_qd).reshape(-1, 6),
                tcp_t=np.array(self.tcp_t),
                tcp_p=np.array(self.tcp_p).reshape(-1, 3),
                tcp_q=np.array(self.tcp_q).reshape(-1, 4),
                can_t=np.array(self.can_t),
                can_p=np.array(self.can_p).reshape(-1, 3),
                simtime_t=np.array(self.simtime_t),
                simtime_ref=np.array(self.simtime_ref),
                ctrl_stop_t=np.array(self.ctrl_stop_t),
                hand_t=np.array(self.hand_t),
            )
            for topic, rows in self.cmds.items():
                k = 'cmd_js' if topic == '/joint_speed' else 'cmd_temp'
                d[k + '_t'] = np.array([r[0] for r in rows])
                d[k + '_v'] = np.array([r[1] for r in rows]).reshape(-1, 6)
                d[k + '_a'] = np.array([r[2] for r in rows])
                d[k + '_src'] = np.array([r[3] for r in rows], dtype=str)
                d[k + '_tfs'] = np.array([r[4] for r in rows], dtype=np.int64)
        return d

    def latest_speed(self):
        """(stamp, max |qd| over the arm joints) of the newest /sim/joint_states, or (None, None)."""
        with self.lock:
            if not self.js_t:
                return None, None
            return self.js_t[-1], float(np.max(np.abs(self.js_qd[-1])))

    def close(self):
        for s in self._subs:
            s.unregister()


def wait_for(predicate, timeout, what, poll=0.05):
    """Poll predicate() until true; AssertionError naming `what` after timeout s (wall time)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(poll)
    raise AssertionError('timed out after %.0f s waiting for %s' % (timeout, what))


def wait_for_cell(truth, timeout=90.0):
    """Until the simulator publishes truth, the UR driver /joint_states and the gripper status."""
    from hand_teleop_msgs.msg import SModel_robot_input

    wait_for(lambda: len(truth.js_t) > 10 and truth.target is not None, timeout, '/sim ground truth')
    deadline = time.monotonic() + timeout
    for topic, cls in (('/joint_states', JointState), ('/SModelRobotInput', SModel_robot_input)):
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError('no %s within %.0f s: the cell did not come up' % (topic, timeout))
            try:
                rospy.wait_for_message(topic, cls, timeout=min(left, 2.0))
                break
            except rospy.ROSException:
                continue
    # Nodes subscribe to /leap_motion_input once they are up: wait until the arm nodes listen.
    wait_for(lambda: _subscriber_count('/leap_motion_input') >= 3, timeout, 'control nodes on /leap_motion_input')


def _subscriber_count(topic):
    try:
        import rosgraph

        master = rosgraph.Master(rospy.get_name())
        _pubs, subs, _srvs = master.getSystemState()
        for name, nodes in subs:
            if name == topic:
                return len([n for n in nodes if n != rospy.get_name()])
    except Exception:
        pass
    return 0


def realtime_priority(priority=10, names=realtime.GRAPH_NODES):
    """Put the graph under test (the simulated cell, drivers, regulator, control nodes) under
    SCHED_FIFO, as a robot PC runs its control stack. On a loaded machine (CI's VM, other jobs
    on a shared one) a SCHED_OTHER node was starved for 100+ ms while the rest ran on: the
    regulator then found its input stale and sent zeros with its stop acceleration (10 rad/s^2),
    or the UR driver sent stopj (4 rad/s^2), and the simulator ran at 0.3-0.9 x real time. Returns
    {node: threads changed} (all 0 without CAP_SYS_NICE: the test then runs unprioritised)."""
    res = realtime.prioritise_graph(rospy.get_name(), priority, names)
    rospy.loginfo('SCHED_FIFO %d for the graph under test: %s', priority, res)
    return res


class SessionPlayer:
    """`rosbag play` of a session bag (the session topics only) in its own process group."""

    def __init__(self, bag, rate=1.0, start=0.0, duration=None, log_path=None):
        cmd = [
            'rosbag',
            'play',
            '--quiet',
            bag,
            '--rate',
            str(rate),
            '--start',
            str(start),
            '--topics',
            '/leap_motion_input',
            '/system_mode',
        ]
        if duration is not None:
            cmd[4:4] = ['--duration', str(duration)]
        self.log = open(log_path or os.devnull, 'w')
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        self.t_start = rospy.get_rostime().to_sec()

    def realtime_priority(self, priority=10):
        """SCHED_FIFO for the player too (the hand input of the run; see realtime_priority())."""
        time.sleep(0.2)  # rosbag play starts its threads first
        return realtime.set_fifo(self.proc.pid, priority)

    def running(self):
        return self.proc.poll() is None

    def wait(self, timeout):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise AssertionError('rosbag play did not finish within %.0f s' % timeout)

    def kill(self):
        """SIGKILL: the session stops at once (no clean shutdown of the publisher)."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(5.0)
        self.log.close()


def arm_limits():
    """(qd_max [rad/s], a [rad/s^2]) per joint from the running arm nodes' parameters. The physical
    acceleration bound is the larger of the commanded-speed limit a_max and the speedj acceleration
    the controller ramps (and brakes) with."""
    qd, a = [], []
    for node in ('reaching_node', 'manipulating_node'):
        qd.append(rospy.get_param('/%s/qd_max' % node))
        speedj_a = rospy.get_param('/%s/speedj_acceleration' % node, 0.0)
        a.append(np.maximum(rospy.get_param('/%s/a_max' % node), speedj_a))
    return np.max(qd, axis=0), np.max(a, axis=0)


def truth_period():
    """Simulated time between two ground-truth samples [s]."""
    return 1.0 / rospy.get_param('/ur5_sim/truth_rate')


def command_limits():
    """(qd_max [rad/s], a_max [rad/s^2]) per joint of the commanded speeds, from the running arm
    nodes' parameters (the larger of the two nodes' values)."""
    qd = [rospy.get_param('/%s/qd_max' % n) for n in ('reaching_node', 'manipulating_node')]
    a = [rospy.get_param('/%s/a_max' % n) for n in ('reaching_node', 'manipulating_node')]
    return np.max(qd, axis=0), np.max(a, axis=0)


def limits_judgement(d, until=None):
    """The analyzer's limits judgement (run_analysis.judge_limits: the command streams command to
    command on their command times, the measured acceleration on the simulator's truth) of a
    TruthLog.arrays() record, cut at `until` [s] if given. Returns (dict, the analyzer's line)."""
    run = ra.RunData()
    cut = (lambda t: t <= until) if until is not None else (lambda t: np.ones(len(t), dtype=bool))
    for k, topic in (('cmd_temp', '/joint_speed_temp'), ('cmd_js', '/joint_speed')):
        t = d.get(k + '_t', np.zeros(0))
        sel = np.nonzero(cut(t))[0]
        run.streams[topic] = [(float(t[i]), d[k + '_v'][i], float(d[k + '_a'][i]), str(d[k + '_src'][i])) for i in sel]
        if k == 'cmd_temp':
            run.temp_tfs = set(int(x) for x in d[k + '_tfs'][sel][:1000])
    sel = cut(d['js_t'])
    run.sim_js_t, run.sim_js_qd = d['js_t'][sel], d['js_qd'][sel]
    run.sim_js_tsim = judge.simulated_times(run.sim_js_t, d['simtime_t'], d['simtime_ref'], truth_period())
    run.controller_stops = [float(t) for t in d.get('ctrl_stop_t', ()) if until is None or t <= until]
    qd_max, a_max = command_limits()
    lim = ra.judge_limits(run, qd_max, a_max)
    return lim, ra.limits_line(lim)


def check_limits_invariant(tc, d, until=None, speed_tol=0.05, table_top_z=0.0):
    """The invariant of every system run (unittest.TestCase tc), up to `until` [s] if given (a
    fault after which a stop may brake harder on purpose): the analyzer's limits line passes
    (every command of /joint_speed_temp and /joint_speed within qd_max and within a_max from
    command to command on the command times, stop commands apart; the measured joint
    acceleration within a_max plus run_analysis.MEASURED_ACCEL_TOL), the simulator's joint speeds
    never above qd_max (1 + speed_tol), and no gripper point below the table top (base_link z =
    table_top_z; whole record). Returns a summary dict."""
    lim, line = limits_judgement(d, until)
    qd_max, _a_max = arm_limits()
    sel = d['js_t'] <= until if until is not None else np.ones(len(d['js_t']), dtype=bool)
    sv = judge.speed_violations(d['js_t'][sel], d['js_qd'][sel], qd_max, speed_tol)
    low = judge.lowest_gripper_z(d['tcp_p'], d['tcp_q']) if len(d['tcp_t']) else np.array([np.inf])
    summary = {
        'limits': line,
        'peak_speed': np.abs(d['js_qd']).max(axis=0).round(3).tolist() if len(d['js_t']) else None,
        'qd_max': list(qd_max),
        'lowest_gripper_z': float(low.min()),
        'speed_violations': len(sv),
        'first_over': [lim.get(k, {}).get('first_over') for k in ('cmd_temp', 'cmd_js')],
    }
    rospy.loginfo('limits invariant: %s', summary)
    print('limits: %s' % line)
    tc.assertTrue(lim.get('cmd_frames', 0) > 0, 'no commands recorded: %s' % line)
    tc.assertTrue(lim['ok'], 'limits over: %s (summary %s)' % (line, summary))
    tc.assertFalse(sv, 'joint speed above qd_max*(1+%.2f): first %s (summary %s)' % (speed_tol, sv[:5], summary))
    tc.assertGreaterEqual(
        float(low.min()),
        table_top_z,
        'gripper point %.4f m below the table top (base_link z=%.3f)' % (low.min(), table_top_z),
    )
    return summary


__all__ = [
    'TruthLog',
    'SessionPlayer',
    'wait_for',
    'wait_for_cell',
    'arm_limits',
    'command_limits',
    'truth_period',
    'limits_judgement',
    'check_limits_invariant',
    'reference_session',
    'workspace_root',
    'realtime_priority',
]
