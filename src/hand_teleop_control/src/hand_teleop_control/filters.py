"""One-Euro filters (Casiez, Roussel & Vogel, CHI 2012) for the palm position and the hand
rotation (no ROS import).

The One-Euro filter is a first-order low-pass whose cutoff rises with the signal's speed:
    cutoff = min_cutoff + beta * |speed|
so a still hand is smoothed strongly (jitter removed) and a fast hand passes with little lag.
That is why it replaces the authors' later 40-sample moving average (~100 ms lag). The speed
itself is low-passed at d_cutoff. Position speed is the norm of the 3-D velocity (m/s), so all
axes share one cutoff and the filter does not distort the direction of motion. The rotation
filter uses the angular speed (rad/s) and moves the estimate along the geodesic.

`enabled=False` turns a filter into a pass-through. A sample with a non-increasing time stamp
is ignored (the previous estimate is returned); a gap longer than `reset_after` restarts the
filter at the new sample, so a hand that reappears is not dragged from its old position.
"""
import math
from dataclasses import dataclass

import numpy as np

from hand_teleop_control import so3


@dataclass(frozen=True)
class OneEuroParams:
    min_cutoff: float = 1.0     # Hz, cutoff at rest
    beta: float = 0.5           # Hz per (m/s) for position, Hz per (rad/s) for rotation
    d_cutoff: float = 1.0       # Hz, cutoff of the speed estimate
    enabled: bool = True
    reset_after: float = 0.5    # s, a longer gap between samples restarts the filter

    def __post_init__(self):
        for name in ('min_cutoff', 'beta', 'd_cutoff', 'reset_after'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)) or v < 0 or \
                    (name != 'beta' and v == 0):
                raise ValueError(f'One-Euro {name} must be {"> 0" if name != "beta" else ">= 0"}, got {v!r}')


def smoothing_factor(cutoff_hz: float, dt: float) -> float:
    """Exponential smoothing factor of a first-order low-pass at cutoff_hz for a step dt (s)."""
    tau = 1.0 / (2.0 * math.pi * cutoff_hz)
    return 1.0 / (1.0 + tau / dt)


class OneEuroPosition:
    """One-Euro filter for a 3-D point (any frame; the caller names it). Scalar math: this runs
    once per hand frame in the control loop."""

    def __init__(self, params: OneEuroParams = OneEuroParams()):
        self.p = params
        self._tau_d = 1.0 / (2.0 * math.pi * params.d_cutoff)
        self.reset()

    def reset(self):
        self._x = None
        self._dx = [0.0, 0.0, 0.0]
        self._t = None

    def __call__(self, x, t: float) -> np.ndarray:
        x0, x1, x2 = float(x[0]), float(x[1]), float(x[2])
        if not (math.isfinite(x0) and math.isfinite(x1) and math.isfinite(x2) and math.isfinite(t)):
            raise ValueError('One-Euro input must be finite')
        if not self.p.enabled:
            return np.array([x0, x1, x2])
        if self._x is None or t - self._t > self.p.reset_after:
            self._x, self._dx, self._t = [x0, x1, x2], [0.0, 0.0, 0.0], t
            return np.array(self._x)
        dt = t - self._t
        if dt <= 0.0:
            return np.array(self._x)
        xp, dxp = self._x, self._dx
        a_d = 1.0 / (1.0 + self._tau_d / dt)
        dx = [dxp[i] + a_d * ((v - xp[i]) / dt - dxp[i]) for i, v in enumerate((x0, x1, x2))]
        speed = math.sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2])
        cutoff = self.p.min_cutoff + self.p.beta * speed
        a = 1.0 / (1.0 + 1.0 / (2.0 * math.pi * cutoff * dt))
        self._x = [xp[0] + a * (x0 - xp[0]), xp[1] + a * (x1 - xp[1]), xp[2] + a * (x2 - xp[2])]
        self._dx = dx
        self._t = t
        return np.array(self._x)


class OneEuroRotation:
    """One-Euro filter for a 3x3 rotation matrix: slerp from the estimate towards the sample."""

    def __init__(self, params: OneEuroParams = OneEuroParams()):
        self.p = params
        self.reset()

    def reset(self):
        self._R = None
        self._w = 0.0
        self._t = None

    def __call__(self, R, t: float) -> np.ndarray:
        R = np.asarray(R, dtype=float)
        if not np.all(np.isfinite(R)) or not math.isfinite(t):
            raise ValueError('One-Euro input must be finite')
        if not self.p.enabled:
            return R.copy()
        if self._R is None or t - self._t > self.p.reset_after:
            self._R, self._w, self._t = R.copy(), 0.0, t
            return R.copy()
        dt = t - self._t
        if dt <= 0.0:
            return self._R.copy()
        rv = so3.log(self._R.T @ R)          # rotation from estimate to sample, estimate's frame
        a_d = smoothing_factor(self.p.d_cutoff, dt)
        self._w += a_d * (float(np.linalg.norm(rv)) / dt - self._w)
        cutoff = self.p.min_cutoff + self.p.beta * self._w
        a = smoothing_factor(cutoff, dt)
        self._R = so3.renormalize(self._R @ so3.exp(a * rv))
        self._t = t
        return self._R.copy()


__all__ = ['OneEuroParams', 'OneEuroPosition', 'OneEuroRotation', 'smoothing_factor']
