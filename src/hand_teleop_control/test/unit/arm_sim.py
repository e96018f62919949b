"""Test helper: an ideal velocity-controlled UR5 (q integrates the last command exactly) driven by
an ArmController with hand frames and 125 Hz ticks interleaved on a simulated clock."""

import numpy as np

from hand_teleop_control.control_laws import ArmController
from hand_teleop_control.hand_mapping import HandMapping, HandSample, map_hand
from hand_teleop_kinematics import ur5_kinematics as kin

Q0 = np.array([0.0, -1.9, 1.9, -1.57, -1.57, 0.0])  # tool0 ~ (0.35, 0.11, 0.41) in base_link, well-conditioned


def left_hand(pos, grab=1.0, normal=(0.0, -1.0, 0.0), direction=(0.0, 0.0, 1.0), stamp=0.0, side='left'):
    """Unity-frame sample: default palm down, fingers forward."""
    return HandSample(
        side,
        True,
        grab,
        0.0,
        np.asarray(pos, float),
        np.asarray(normal, float),
        np.asarray(direction, float),
        stamp=stamp,
    )


class ArmSim:
    def __init__(self, cfg, q0=Q0, mode=None, mapping=HandMapping()):
        self.ctrl = ArmController(cfg)
        self.cfg = cfg
        self.mode = cfg.law if mode is None else mode
        self.mapping = mapping
        self.q = np.array(q0, float)
        self.qd = np.zeros(6)
        self.t = 0.0
        self.next_tick = 0.0
        self.commands = []  # (t, ArmCommand)
        self.silent_steps = 0
        self.joint_states_fresh = True
        self.post = None  # optional (MappedHand, t) -> MappedHand, e.g. the One-Euro filters
        self.trace = None  # a list: (t, q) is appended at every step

    def _advance(self, t):
        self.q = self.q + self.qd * (t - self.t)
        self.t = t

    def _step(self):
        if self.trace is not None:
            self.trace.append((self.t, self.q.copy()))
        q_time = self.t if self.joint_states_fresh else -10.0
        cmd = self.ctrl.step(self.t, self.mode, self.q, q_time, self.qd)
        if cmd is None:
            self.silent_steps += 1
            self.qd = np.zeros(6) if not self.commands else self.qd  # nobody commands: keep (regulator repeats)
        else:
            self.commands.append((self.t, cmd))
            self.qd = cmd.velocities
        self.next_tick = self.t + self.cfg.dt

    def run(self, duration, hand_fn=None, frame_dt=0.01):
        """Run for `duration` s; hand_fn(t) -> HandSample or None (lost) or 'skip' (no frame)."""
        t_end = self.t + duration
        next_frame = self.t
        while True:
            t_ev = min(next_frame if hand_fn else np.inf, self.next_tick)
            if t_ev > t_end:
                break
            self._advance(t_ev)
            if hand_fn is not None and next_frame <= self.next_tick:
                s = hand_fn(self.t)
                next_frame += frame_dt
                if s == 'skip':
                    if self.t >= self.next_tick:
                        self._step()
                    continue
                if s is None:
                    self.ctrl.hand_frame(None, self.t, 'hand not present')
                else:
                    try:
                        mh = map_hand(s, self.mapping)
                        self.ctrl.hand_frame(mh if self.post is None else self.post(mh, self.t), self.t)
                    except ValueError as e:
                        self.ctrl.hand_frame(None, self.t, str(e))
            self._step()
        self._advance(t_end)

    def tool(self):
        return kin.forward(self.q)
