"""Where the next arm command is limited from: the stream the arm receives (/joint_speed).

Every command differs from the previous command of that stream by at most a_max dt. The previous
command is this node's own, unless the stream shows a later one that is not: a stop (the
regulator's zeros, braking at their own acceleration) or the other arm node's last command."""

import math
from typing import Optional, Tuple

import numpy as np

from hand_teleop_control import safety


class CommandStream:
    """The newest command of the arm's stream and, during a stop, what that stop brakes from."""

    def __init__(self, dt: float, max_frame_interval: float, a_max_top: float):
        self.dt = dt
        self.max_frame_interval = max_frame_interval
        self.a_max_top = a_max_top  # rad/s^2, max(a_max): zeros sent faster are a stop
        # (velocities, command time, is a stop)
        self._last: Optional[Tuple[np.ndarray, float, bool]] = None
        # the last non-stop command before the current stop, the stop's acceleration and start time
        self._stop_brake: Optional[Tuple[Optional[np.ndarray], float, float]] = None

    def observe(self, velocities, t: float, acceleration: float):
        """A command of the stream at its command time t with its speedj acceleration [rad/s^2].
        All-zero speeds sent with an acceleration above a_max are a stop (controller-side braking)."""
        try:
            v = np.array(velocities, dtype=float).reshape(-1)
            a = float(acceleration)
        except (TypeError, ValueError):
            return
        if v.shape != (6,) or not np.all(np.isfinite(v)) or not (math.isfinite(t) and math.isfinite(a)):
            return
        stop = not np.any(v) and a > self.a_max_top * (1.0 + 1e-9)
        if stop and not (self._last is not None and self._last[2]):
            before = None if self._last is None else self._last[0]
            self._stop_brake = (before, a, t)
        self._last = (v, float(t), stop)

    def limiter_start(
        self, now: float, t_prev: Optional[float], qd_prev: np.ndarray, qd_measured
    ) -> Tuple[np.ndarray, float]:
        """(speed [rad/s] the next command is limited from, time step [s], at most one period),
        given this node's last command qd_prev at t_prev (None: none since activation)."""
        dt = self.dt
        s = self._last
        live = s is not None and now - s[1] <= self.max_frame_interval
        # a stop that began before this node's last command only had not seen that command yet
        later = s is not None and (
            t_prev is None
            or (s[1] > t_prev and not np.array_equal(s[0], qd_prev) and (not s[2] or self._stop_brake[2] > t_prev))
        )
        if live and later:
            if not s[2]:
                return s[0].copy(), min(max(now - s[1], 1e-6), dt)
            before, a, t0 = self._stop_brake
            if before is not None:  # (the step counts from the start of the stop)
                return safety.decelerate_to_rest(before, a, max(now - t0, 1e-9)), min(max(now - t0, 1e-6), dt)
        elif t_prev is not None:
            return qd_prev, min(max(now - t_prev, 1e-6), dt)
        qm = None if qd_measured is None else np.asarray(qd_measured, dtype=float)
        ok = qm is not None and qm.shape == (6,) and np.all(np.isfinite(qm))
        return (qm.copy() if ok else np.zeros(6)), dt
