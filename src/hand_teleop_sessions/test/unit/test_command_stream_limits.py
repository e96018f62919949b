"""Limits hold in the command stream: both arm controllers, a publishing-regulator model and a
speedj arm on one simulated clock; every command the arm receives (the controllers' and the
regulator's stop zeros) is judged command to command by the analyzer's judge_command_stream:
|v| <= qd_max and |dv| <= a_max dt, dt the command-time difference, the command after a stop
judged against the speed the stop's braking has reached. Scenarios: burst-delivered hand frames,
a VM freeze (regulator stop, then the frames of the freeze in one burst and the reference
catch-up), a clutch re-engage, stops (stale joint_states, software stop) and the
reaching <-> manipulating hand-over."""

from collections import deque

import numpy as np
import pytest

from hand_teleop_control.control_laws import MANIPULATING, REACHING, ArmController
from hand_teleop_control.control_params import shipped_arm_config
from hand_teleop_control.hand_mapping import HandMapping, HandSample, map_hand
from hand_teleop_sessions import run_analysis as ra

DT = 0.008
STALE = 0.1  # s, the regulator's stale_timeout
STOP_A = 10.0  # rad/s^2, the regulator's stop_acceleration
JS_LAG = 2  # control periods: age of /joint_states (driver + transport)
Q0 = np.array([0.0, -1.9, 1.9, -1.57, -1.57, 0.0])  # as hand_teleop_control's test/unit/arm_sim.py


def left_hand(pos, grab=1.0, stamp=0.0):
    """Unity-frame sample: palm down, fingers forward (arm_sim.left_hand of the control tests)."""
    return HandSample(
        'left',
        True,
        grab,
        0.0,
        np.asarray(pos, float),
        np.array([0.0, -1.0, 0.0]),
        np.array([0.0, 0.0, 1.0]),
        stamp=stamp,
    )


class Cell:
    """Two arm controllers -> regulator -> speedj arm (the arm's speed ramps to each command at
    the command's acceleration, as ur5_sim's joint controller does); /joint_states lag JS_LAG
    periods behind the arm."""

    def __init__(self, mode=REACHING):
        self.nodes = {law: ArmController(shipped_arm_config(law)) for law in (REACHING, MANIPULATING)}
        self.cfg = self.nodes[REACHING].cfg
        self.mode = mode
        self.t = 0.0
        self.q = np.array(Q0, float)
        self.v = np.zeros(6)  # the controller's speed (what the arm does)
        self.goal, self.goal_a = np.zeros(6), 3.0
        self.last_input = None  # time of the newest controller command (regulator)
        self.stream = []  # (command time, v, a, source): what the arm received
        self.js = deque([(0.0, self.q.copy(), self.v.copy())], maxlen=JS_LAG + 1)
        self.js_fresh = True
        self.hand_pos = np.array([0.0, 0.2, 0.3])  # Unity frame, m
        self.hand_vel = np.zeros(3)
        self.grab = 1.0
        self.stamp = 0.0

    def send(self, src, v, a):
        v = np.array(v, float)
        self.stream.append((self.t, v, float(a), src))
        for n in self.nodes.values():
            observe = getattr(n, 'observe_command', None)
            if observe is not None:
                observe(v, self.t, a)
        self.goal, self.goal_a = v, a

    def frame(self, arrival=None):
        """One hand frame of the current hand state, stamped 10 ms after the previous one."""
        self.stamp += 0.01
        self.hand_pos = self.hand_pos + self.hand_vel * 0.01
        mh = map_hand(left_hand(self.hand_pos, grab=self.grab, stamp=self.stamp), HandMapping())
        for n in self.nodes.values():
            n.hand_frame(mh, self.t if arrival is None else arrival)

    def tick(self, frames=1, regulator_first=False):
        """Hand frames, the regulator and the controllers, then the arm moves one period."""
        for _ in range(frames):
            self.frame()
        if regulator_first:
            self.regulator()
        t_js, q_js, qd_js = self.js[0]
        for law, n in self.nodes.items():
            cmd = n.step(self.t, self.mode, q_js, t_js if self.js_fresh else -10.0, qd_js)
            if cmd is not None:
                self.send(law, cmd.velocities, cmd.acceleration)
                self.last_input = self.t
        if not regulator_first:
            self.regulator()
        self.move(DT)

    def regulator(self):
        if self.last_input is not None and self.t - self.last_input > STALE:
            self.send('regulator', np.zeros(6), STOP_A)

    def move(self, dt):
        delta = self.goal - self.v
        lead = float(np.max(np.abs(delta)))
        v0 = self.v
        self.v = self.goal.copy() if lead <= self.goal_a * dt else self.v + delta * (self.goal_a * dt / lead)
        self.q = self.q + 0.5 * (v0 + self.v) * dt
        self.t += dt
        self.js.append((self.t, self.q.copy(), self.v.copy()))

    def run(self, secs, **kw):
        for _ in range(int(round(secs / DT))):
            self.tick(**kw)

    def freeze(self, secs):
        """The whole machine stops for secs (the arm's controller, elsewhere, runs on); hand
        frames of that time arrive afterwards in one burst."""
        n = int(round(secs / 0.01))
        self.move(secs)
        for _ in range(n - 1):
            self.frame(arrival=self.t)

    def judge(self):
        cfg = self.cfg
        res = ra.judge_command_stream(self.stream, cfg.limits.qd_max, cfg.limits.a_max)
        assert res['frames_over'] == 0, res
        return res


def moving_cell(mode=REACHING, speed=(0.15, 0.0, -0.1)):
    c = Cell(mode)
    c.run(0.1)  # engage, at rest
    c.hand_vel = np.array(speed)  # hand moving (Unity frame, m/s)
    c.run(0.6)
    assert np.max(np.abs(c.v)) > 0.1, 'the arm should be moving'
    return c


def test_steady_motion_is_within_the_limits():
    c = moving_cell()
    res = c.judge()
    assert res['n'] > 80 and res['accel_ratio_max'] > 0.3


def test_burst_delivered_hand_frames():
    c = moving_cell()
    for _ in range(3):
        c.run(0.06, frames=0)  # hand frames held up 60 ms ...
        c.tick(frames=6)  # ... then delivered at once
        c.run(0.1)
    c.judge()


@pytest.mark.parametrize('secs', [0.06, 0.15, 0.4])
def test_freeze_then_catch_up(secs):
    """A VM freeze: nobody runs; afterwards the regulator finds its input stale (stop zeros at its
    stop acceleration) before the controller runs again, with the frozen frames in one burst."""
    c = moving_cell()
    c.freeze(secs)
    c.tick(regulator_first=True)
    c.run(0.5)
    res = c.judge()
    if secs > STALE:
        assert res['stop_commands'] == 1


def test_clutch_reengage_while_the_arm_still_moves():
    c = moving_cell()
    c.grab = 0.5  # clutch opens: ramp down
    c.run(0.05)
    c.grab = 1.0  # re-engaged before the arm is at rest
    c.run(0.4)
    c.judge()


def test_stale_joint_states_brake_within_the_limit():
    c = moving_cell()
    c.js_fresh = False
    c.run(0.3)
    assert not np.any(c.stream[-1][1]), 'stale joint_states must bring the arm to rest'
    c.js_fresh = True
    c.run(0.4)
    c.judge()


def test_software_stop_and_release():
    c = moving_cell()
    c.mode = 'software_stop'
    c.run(0.5)  # ramp to rest, then silent: the regulator's zeros
    c.mode = REACHING
    c.run(0.4)
    c.judge()


@pytest.mark.parametrize('first, second', [(REACHING, MANIPULATING), (MANIPULATING, REACHING)])
def test_hand_over_between_the_arm_nodes(first, second):
    """The newly active node continues from the stream's last command (the other node's), not
    from the lagging measured speed, zero, or its own stale last command."""
    c = moving_cell(first)
    c.mode = second
    c.run(0.4)
    c.mode = first  # and back, with the first node's own last command stale
    c.run(0.4)
    c.judge()


def test_a_step_in_the_stream_is_caught():
    """The judge itself: one command over a_max dt; after a stop, a command that neither
    restarts from the stop's braking nor continues the command before the stop."""
    lim = shipped_arm_config(REACHING).limits
    v = np.array([0.3, 0, 0, 0, 0, 0])
    s = [(0.0, 0 * v, 3.0, 'n'), (0.008, 0.024 / 0.3 * v, 3.0, 'n'), (0.016, v, 3.0, 'n')]
    assert ra.judge_command_stream(s, lim.qd_max, lim.a_max)['frames_over'] == 1
    s = [(0.0, v, 3.0, 'n'), (0.03, 0 * v, STOP_A, 'r'), (0.038, 0 * v, STOP_A, 'r'), (0.046, -v, 3.0, 'n')]
    res = ra.judge_command_stream(s, lim.qd_max, lim.a_max)
    assert res['stop_commands'] == 1 and res['over_by_source'] == {'n': 1}
    # restarting from where the braking (10 rad/s^2 for 16 ms: 0.3 -> 0.14) has got to is fine,
    s[-1] = (0.046, 0.14 / 0.3 * v + 0.02, 3.0, 'n')
    assert ra.judge_command_stream(s, lim.qd_max, lim.a_max)['frames_over'] == 0
    # and so is continuing the command before the stop (within a_max over the 46 ms gap)
    s[-1] = (0.046, v * 1.4, 3.0, 'n')
    assert ra.judge_command_stream(s, lim.qd_max, lim.a_max)['frames_over'] == 0


def test_hard_stop_then_resume():
    """The arm node's hard stop (hand input older than hand_stop_timeout): zero speed at once, sent
    with the stop acceleration (a stop, counted apart); when frames come again the motion restarts
    from rest within a_max."""
    c = moving_cell()
    node = c.nodes[c.mode]
    c.move(c.cfg.dt)  # the next control cycle: the hard stop replaces its command
    cmd = node.hard_stop(c.t)
    assert not np.any(cmd.velocities) and cmd.events == ['hand_stop']
    c.send(c.mode, cmd.velocities, 40.0)  # published by the node itself
    for _ in range(6):  # no input: the controller brakes at 40 rad/s^2 to rest
        c.move(c.cfg.dt)
    assert not np.any(c.v)
    c.run(0.5)  # frames again
    assert np.max(np.abs(c.v)) > 0.1, 'the arm should move again'
    assert c.judge()['stop_commands'] == 1
