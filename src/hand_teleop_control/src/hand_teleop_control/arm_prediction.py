"""Prediction lead of the hand pose (see control_laws): what goes into the displacement budget is
the motion of p + L, L = tau v s^2 / (s^2 + floor^2), v the hand velocity low-passed twice."""

import math

import numpy as np

PREDICTION_SPEED_FLOOR = 0.02  # m/s, hand speeds well below this get (almost) no prediction lead
PREDICTION_RATE_FLOOR = 0.1  # rad/s, same for the hand's angular speed
POSITION, ROTATION = 0, 1


class HandPredictor:
    """Lead of the predicted hand position (and rotation, if `rotation`), base_link."""

    def __init__(self, prediction_time: float, prediction_cutoff: float, rotation: bool):
        self.prediction_time = prediction_time
        self.prediction_cutoff = prediction_cutoff
        self.rotation = rotation
        self.reset()

    def reset(self):
        # per POSITION (m/s, m) and ROTATION (rad/s, rad): [stage 1 (3), stage 2 = v (3), lead L (3)]
        self._state = [[0.0] * 9, [0.0] * 9]
        self._lead_share = [1.0, 1.0]  # share of the lead not dropped by a limit

    def predict(self, dp, rv, interval):
        """The displacement (and rotation) between the last two frames of the predicted hand pose
        p + L: dp + L_k - L_{k-1}, L = c prediction_time v s^2 / (s^2 + floor^2), v the hand
        velocity low-passed (lag 1 / (2 pi prediction_cutoff)), s = |v| (the floor keeps the
        velocity noise of a hand at rest out of the lead). The lead terms telescope: over a motion
        from rest to rest they sum to zero, so the integral of the commanded motion is still the
        hand motion. c (1 at rest) is the share of the lead not dropped by a limit (drop_lead)."""
        # two first-order stages at twice the cutoff: the lag of one stage at the cutoff, with
        # less of the frame-to-frame velocity noise passed into the lead
        a = 1.0 / (1.0 + 1.0 / (4.0 * math.pi * self.prediction_cutoff * interval))
        dp = np.array(self._predict_one(POSITION, dp.tolist(), interval, a, PREDICTION_SPEED_FLOOR))
        if self.rotation:
            rv = np.array(self._predict_one(ROTATION, rv.tolist(), interval, a, PREDICTION_RATE_FLOOR))
        return dp, rv

    def _predict_one(self, i, d, interval, a, floor):
        """predict() for the position or the rotation on Python floats (runs per frame in the
        control loop; numpy on 3-vectors costs more in call overhead)."""
        st = self._state[i]
        v2 = 0.0
        for k in range(3):
            st[k] += a * (d[k] / interval - st[k])
            st[3 + k] += a * (st[k] - st[3 + k])
            v2 += st[3 + k] * st[3 + k]
        if v2 < floor * floor:
            self._lead_share[i] = 1.0
        tau = self.prediction_time * self._lead_share[i]
        g = tau * v2 / (v2 + floor * floor) if v2 > 0.0 else 0.0
        out = []
        for k in range(3):
            lead = g * st[3 + k]
            out.append(d[k] + lead - st[6 + k])
            st[6 + k] = lead
        return out

    def drop_lead(self, dropped, i):
        """A limit dropped `dropped` (m or rad, base_link) of the reference (i: POSITION or
        ROTATION): count it against the lead first (its share c shrinks, without a displacement),
        or the lead's later retraction would take it off the hand motion again."""
        st = self._state[i]
        n2 = st[6] * st[6] + st[7] * st[7] + st[8] * st[8]
        if n2 == 0.0:
            return
        along = -(float(dropped[0]) * st[6] + float(dropped[1]) * st[7] + float(dropped[2]) * st[8]) / n2
        if along <= 0.0:
            return
        keep = max(0.0, 1.0 - along)
        self._lead_share[i] *= keep
        st[6] *= keep
        st[7] *= keep
        st[8] *= keep
