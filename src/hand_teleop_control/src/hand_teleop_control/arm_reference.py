"""Execution reference of tool0 (see control_laws): where the hand has put the arm, whatever the
arm executed; kept on a leash around the measured pose, with its recent history for old states."""

import math
from collections import deque
from typing import Callable, List, Optional

import numpy as np

from hand_teleop_kinematics import so3

POSITION, ROTATION = 0, 1


class ExecutionReference:
    """Reference pose (p, R) in base_link; None until anchored at a measured pose."""

    def __init__(
        self,
        max_error: float,
        max_rotation_error: float,
        on_drop: Callable[[np.ndarray, int], None] = lambda dropped, i: None,
    ):
        self.max_error = max_error  # m, leash of the position
        self.max_rotation_error = max_rotation_error  # rad, leash of the orientation
        self.on_drop = on_drop  # (dropped m or rad, POSITION/ROTATION) by the leash
        self.p: Optional[np.ndarray] = None
        self.R: Optional[np.ndarray] = None
        self.events: List[str] = []  # of the last update(): 'tracking_limit'
        self.error = np.zeros(3)  # m, reference minus tool0 at the last update
        self._hist = deque(maxlen=64)  # (t, p, R) of the reference at the last updates

    @property
    def anchored(self) -> bool:
        return self.p is not None

    def clear(self):
        self.p = self.R = None

    def advance(self, dp):
        """Move the position by dp [m] (the hand motion the budget gave away)."""
        if self.p is not None:
            self.p = self.p + dp

    def rotate(self, rv):
        """Turn the orientation by exp(rv), rv [rad] in base_link, applied on the left."""
        self.R = so3.exp(rv) @ self.R

    def shift(self, d):
        """A limit (the workspace wall) holds back d [m]: taken out of the reference and its history."""
        self.p = self.p + d
        self._hist = deque(((t_h, p_h + d, R_h) for t_h, p_h, R_h in self._hist), maxlen=self._hist.maxlen)

    def update(self, B, now, q_time):
        """Anchor the reference at the measured pose B if there is none, keep it on its leash
        (event 'tracking_limit'). Returns the (position, rotation) error of B against the
        reference as it was when B was measured (q_time): joint_states are up to
        joint_state_timeout old on a loaded machine, and their age is not a shortfall."""
        self.events = []
        p, R = B[:3, 3], B[:3, :3]
        if self.p is None:
            self.p, self.R = p.copy(), R.copy()
            self._hist.clear()
        self._hist.append((now, self.p, self.R))  # (p and R are replaced, never changed in place)
        _t, rp, rR = self._hist[0]
        for t_h, p_h, R_h in reversed(self._hist):
            if t_h <= q_time:
                rp, rR = p_h, R_h
                break
        e = rp - p
        n = math.sqrt(e.dot(e))  # = np.linalg.norm(e)
        if n > self.max_error:
            shift = e * (self.max_error / n - 1.0)
            e = e + shift
            self.shift(shift)
            self.on_drop(shift, POSITION)
            self.events.append('tracking_limit')
        er = so3.log(rR @ R.T)
        nr = math.sqrt(er.dot(er))
        if nr > self.max_rotation_error:
            turn_v = er * (self.max_rotation_error / nr - 1.0)
            self.on_drop(turn_v, ROTATION)
            turn = so3.exp(turn_v)
            er = so3.log(turn @ rR @ R.T)
            self.R = turn @ self.R
            self._hist = deque(((t_h, p_h, turn @ R_h) for t_h, p_h, R_h in self._hist), maxlen=self._hist.maxlen)
            if not self.events:
                self.events.append('tracking_limit')
        self.error = e
        return e, er
