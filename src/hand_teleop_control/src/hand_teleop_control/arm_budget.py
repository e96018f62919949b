"""Displacement budget (see control_laws): the hand motion between two frames is pending and
spread over the next frame interval; each cycle executes v*dt, never more than what is pending."""

import math
from typing import Callable, Optional

import numpy as np

POSITION, ROTATION = 0, 1


def leash(v, limit):
    """v scaled down to norm `limit` if longer: motion held back (limits, a stalled arm) is
    kept pending up to the leash, never stored as a jump."""
    n = math.sqrt(v.dot(v))  # = np.linalg.norm(v), without its call overhead
    return v * (limit / n) if n > limit else v


class DisplacementBudget:
    """Pending translation [m] and rotation [rad] (base_link), their spreading speeds and the
    speed of the last command that took from them."""

    def __init__(
        self,
        dt: float,
        max_run: float,
        max_pending: float,
        max_pending_rotation: float,
        on_drop: Callable[[np.ndarray, int], None] = lambda dropped, i: None,
    ):
        self.dt = dt
        self.max_run = max_run  # s, no command runs longer (regulator / driver stale timeouts)
        self.max_pending = max_pending  # m, leash of the pending translation
        self.max_pending_rotation = max_pending_rotation  # rad, same for the rotation
        self.on_drop = on_drop  # (dropped m or rad, POSITION/ROTATION) by the leash
        self.pending_p = np.zeros(3)
        self.pending_r = np.zeros(3)
        self.v = np.zeros(3)  # m/s, spreading speed of pending_p
        self.w = np.zeros(3)  # rad/s, of pending_r
        self.cmd_v = np.zeros(3)  # m/s, translation velocity of the last command
        self.cmd_w = np.zeros(3)  # rad/s, angular velocity of the last command
        self.interval = 0.0  # s, interval between the last two hand frames
        self.taken_p = np.zeros(3)  # m, what the last consume() took (cmd_v * elapsed)
        self.taken_r = np.zeros(3)  # rad, same for the rotation
        self._t_used: Optional[float] = None  # accounted up to this time

    def clear(self):
        """Nothing pending, nothing spreading, nothing commanded."""
        self.pending_p[:] = 0.0
        self.pending_r[:] = 0.0
        self.v[:] = 0.0
        self.w[:] = 0.0
        self.stop_commanding()

    def hold(self):
        """Stop taking from the budget, keeping what is pending (a late frame continues)."""
        self.v[:] = 0.0
        self.w[:] = 0.0
        self.stop_commanding()

    def stop_commanding(self):
        self.cmd_v = np.zeros(3)
        self.cmd_w = np.zeros(3)

    def consume(self, now) -> float:
        """Remove what the last command executed since the budget was last updated; returns that
        time [s]. The budget may go slightly negative (the arm ran on while a frame was late);
        the next frame's displacement pays that back, so late frames cause no drift."""
        elapsed = 0.0 if self._t_used is None else min(max(0.0, now - self._t_used), self.max_run)
        self._t_used = now if self._t_used is None else max(now, self._t_used)
        self.taken_p = self.cmd_v * elapsed
        self.taken_r = self.cmd_w * elapsed
        self.pending_p -= self.taken_p
        self.pending_r -= self.taken_r
        return elapsed

    def add(self, dp, rv, interval, rotation: bool):
        """A frame's displacement dp [m] (and rotation rv [rad] if `rotation`), spread over interval."""
        self.pending_p += dp
        held = leash(self.pending_p, self.max_pending)
        if held is not self.pending_p:
            self.on_drop(held - self.pending_p, POSITION)
            self.pending_p = held
        self.v = self.pending_p / interval
        if rotation:
            self.pending_r += rv
            held = leash(self.pending_r, self.max_pending_rotation)
            if held is not self.pending_r:
                self.on_drop(held - self.pending_r, ROTATION)
                self.pending_r = held
            self.w = self.pending_r / interval

    def step_amount(self, now, frame_due, pend, vel):
        """Displacement of the next cycle: v*dt while the next frame is due (now < frame_due);
        once it is overdue, no more than what is pending (and nothing if that points backwards)."""
        s = vel * self.dt
        if now < frame_due:
            return s
        if float(pend @ vel) <= 0.0:
            return np.zeros(3)
        return pend.copy() if float(s @ s) >= float(pend @ pend) else s
