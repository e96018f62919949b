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

from hand_teleop_kinematics import so3


@dataclass(frozen=True)
class OneEuroParams:
    min_cutoff: float = 1.0  # Hz, cutoff at rest
    beta: float = 0.5  # Hz per (m/s) for position, Hz per (rad/s) for rotation
    d_cutoff: float = 1.0  # Hz, cutoff of the speed estimate
    enabled: bool = True
    reset_after: float = 0.5  # s, a longer gap between samples restarts the filter

    def __post_init__(self):
        for name in ('min_cutoff', 'beta', 'd_cutoff', 'reset_after'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)) or v < 0 or (name != 'beta' and v == 0):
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
    """One-Euro filter for a 3x3 rotation matrix: slerp from the estimate towards the sample.
    Scalar math on row tuples (the estimate is kept as rows): numpy on 3x3 costs more in call
    overhead than the arithmetic."""

    def __init__(self, params: OneEuroParams = OneEuroParams()):
        self.p = params
        self.reset()

    def reset(self):
        self._R = None  # estimate, three row tuples
        self._w = 0.0
        self._t = None

    def __call__(self, R, t: float) -> np.ndarray:
        R = np.asarray(R, dtype=float)
        S = R.tolist()
        (s00, s01, s02), (s10, s11, s12), (s20, s21, s22) = S
        if not (
            math.isfinite(s00 + s01 + s02 + s10 + s11 + s12 + s20 + s21 + s22) or np.all(np.isfinite(R))
        ) or not math.isfinite(t):
            raise ValueError('One-Euro input must be finite')
        if not self.p.enabled:
            return R.copy()
        if self._R is None or t - self._t > self.p.reset_after:
            self._R, self._w, self._t = S, 0.0, t
            return R.copy()
        dt = t - self._t
        if dt <= 0.0:
            return np.array(self._R)
        (e00, e01, e02), (e10, e11, e12), (e20, e21, e22) = self._R
        # rotation from estimate to sample, in the estimate's frame: E^T S
        M = (
            (e00 * s00 + e10 * s10 + e20 * s20, e00 * s01 + e10 * s11 + e20 * s21, e00 * s02 + e10 * s12 + e20 * s22),
            (e01 * s00 + e11 * s10 + e21 * s20, e01 * s01 + e11 * s11 + e21 * s21, e01 * s02 + e11 * s12 + e21 * s22),
            (e02 * s00 + e12 * s10 + e22 * s20, e02 * s01 + e12 * s11 + e22 * s21, e02 * s02 + e12 * s12 + e22 * s22),
        )
        rv = so3.log_rows(M)
        if rv is None:  # within 1e-4 rad of a half turn
            rv = so3.log(np.array(M)).tolist()
        x, y, z = rv
        a_d = smoothing_factor(self.p.d_cutoff, dt)
        self._w += a_d * (math.sqrt(x * x + y * y + z * z) / dt - self._w)
        cutoff = self.p.min_cutoff + self.p.beta * self._w
        a = smoothing_factor(cutoff, dt)
        (x00, x01, x02), (x10, x11, x12), (x20, x21, x22) = so3.exp_rows((a * x, a * y, a * z))
        self._R = so3.renormalize_rows(
            (
                (
                    e00 * x00 + e01 * x10 + e02 * x20,
                    e00 * x01 + e01 * x11 + e02 * x21,
                    e00 * x02 + e01 * x12 + e02 * x22,
                ),
                (
                    e10 * x00 + e11 * x10 + e12 * x20,
                    e10 * x01 + e11 * x11 + e12 * x21,
                    e10 * x02 + e11 * x12 + e12 * x22,
                ),
                (
                    e20 * x00 + e21 * x10 + e22 * x20,
                    e20 * x01 + e21 * x11 + e22 * x21,
                    e20 * x02 + e21 * x12 + e22 * x22,
                ),
            )
        )
        self._t = t
        return np.array(self._R)


__all__ = ['OneEuroParams', 'OneEuroPosition', 'OneEuroRotation', 'smoothing_factor']
