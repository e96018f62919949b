"""UR joint-space motion generator (pure numpy): what the controller does with speedj, stopj,
servoj and movej, producing q_target / qd_target / qdd_target every control step.

Semantics (reference ur_controller.md §3): speedj ramps *all* joints linearly together toward the
requested speeds, the leading axis (largest speed change) using acceleration `a`; stopj
decelerates the same way to rest; requested speeds beyond a joint's speed limit scale the whole
vector down (direction kept); movej follows a synchronised trapezoidal profile; servoj tracks a
position setpoint with a first-order lag of `lookahead_time` scaled by `gain`. Positions are kept
inside the joint limits (the joint stops at a limit).
"""

import math

import numpy as np

from hand_teleop_kinematics import ur5_model


def _sync_ramp(qd, qd_goal, a, dt):
    """Move qd toward qd_goal by at most a*dt on the leading axis, all axes in proportion."""
    delta = qd_goal - qd
    lead = float(np.max(np.abs(delta)))
    if lead <= a * dt or lead == 0.0:
        return qd_goal.copy(), True
    return qd + delta * (a * dt / lead), False


class JointController:
    """Joint motion generator. Call one of the command methods, then `step(dt)` every control tick.

    All vectors are in joint order shoulder_pan ... wrist_3; angles rad, speeds rad/s,
    accelerations rad/s^2.
    """

    IDLE, SPEED, STOP, SERVO, MOVE = 'idle', 'speed', 'stop', 'servo', 'move'

    def __init__(
        self, q0, speed_limits=ur5_model.SPEED_LIMIT, lower=ur5_model.POSITION_LOWER, upper=ur5_model.POSITION_UPPER
    ):
        self.speed_limits = np.asarray(speed_limits, dtype=float)
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.reset(q0)

    def reset(self, q0):
        self.q = np.array(q0, dtype=float)
        self.qd = np.zeros(6)
        self.qdd = np.zeros(6)
        self.mode = self.IDLE
        self._goal_qd = np.zeros(6)
        self._a = 1.0
        self._servo_q = None
        self._servo_tau = 0.03
        self._move = None

    # ----- commands -----
    def limit_speeds(self, qd):
        """Scale a speed vector down uniformly so no joint exceeds its speed limit."""
        qd = np.asarray(qd, dtype=float)
        ratio = np.max(np.abs(qd) / self.speed_limits)
        return qd / ratio if ratio > 1.0 else qd.copy()

    def speed(self, qd, a):
        self.mode = self.SPEED
        self._goal_qd = self.limit_speeds(qd)
        self._a = float(a)

    def stop(self, a):
        """Decelerate to rest with leading-axis deceleration a."""
        if self.mode == self.IDLE:
            return
        self.mode = self.STOP
        self._goal_qd = np.zeros(6)
        self._a = float(a)

    def servo(self, q, lookahead_time=0.1, gain=300.0):
        self.mode = self.SERVO
        self._servo_q = np.clip(np.asarray(q, dtype=float), self.lower, self.upper)
        # Higher gain tracks faster; the default gain 300 gives a lag of lookahead_time.
        self._servo_tau = max(float(lookahead_time) * 300.0 / float(gain), 1e-3)

    def move(self, q_goal, a=1.4, v=1.05, t=0.0):
        """Start a synchronised trapezoidal joint move from rest-or-current state to q_goal.

        If t > 0 the move takes t seconds (a and v ignored, as on the controller)."""
        q_goal = np.clip(np.asarray(q_goal, dtype=float), self.lower, self.upper)
        dist = q_goal - self.q
        lead = float(np.max(np.abs(dist)))
        if lead < 1e-9:
            self._move = None
            self.mode = self.STOP
            self._goal_qd = np.zeros(6)
            self._a = max(a, 1e-3)
            return
        # Normalised path parameter s in [0, 1]; leading axis sees speed v, acceleration a.
        lead_speed_limit = float(np.min(self.speed_limits / np.maximum(np.abs(dist) / lead, 1e-12)))
        v = min(float(v), lead_speed_limit)
        a = float(a)
        if t and t > 0:
            # Duration t with a symmetric trapezoid using 1/3 of the time for each ramp.
            v = 1.5 * lead / t
            a = v / (t / 3.0)
        t_acc = v / a
        if a * t_acc * t_acc > lead:  # triangular profile
            t_acc = math.sqrt(lead / a)
            v = a * t_acc
            t_flat = 0.0
        else:
            t_flat = (lead - a * t_acc * t_acc) / v
        self._move = dict(
            q0=self.q.copy(),
            dir=dist / lead,
            lead=lead,
            a=a,
            v=v,
            t_acc=t_acc,
            t_flat=t_flat,
            t=0.0,
            total=2 * t_acc + t_flat,
        )
        self.mode = self.MOVE

    @property
    def move_done(self):
        return self.mode != self.MOVE

    @property
    def at_rest(self):
        return self.mode == self.IDLE

    def speed_reached(self):
        return bool(np.all(np.abs(self.qd - self._goal_qd) < 1e-9))

    # ----- integration -----
    def _move_profile(self, t):
        m = self._move
        a, v, ta, tf = m['a'], m['v'], m['t_acc'], m['t_flat']
        if t <= ta:
            return 0.5 * a * t * t, a * t
        if t <= ta + tf:
            return 0.5 * a * ta * ta + v * (t - ta), v
        td = min(t - ta - tf, ta)
        return 0.5 * a * ta * ta + v * tf + v * td - 0.5 * a * td * td, max(v - a * td, 0.0)

    def step(self, dt):
        """Advance the target state by dt seconds; returns (q, qd, qdd) targets."""
        qd_prev = self.qd.copy()
        if self.mode in (self.SPEED, self.STOP):
            self.qd, reached = _sync_ramp(self.qd, self._goal_qd, self._a, dt)
            if self.mode == self.STOP and reached:
                self.mode = self.IDLE
            self.q = self.q + 0.5 * (qd_prev + self.qd) * dt
        elif self.mode == self.SERVO:
            qd = self.limit_speeds((self._servo_q - self.q) / max(self._servo_tau, dt))
            self.qd = qd
            self.q = self.q + qd * dt
        elif self.mode == self.MOVE:
            m = self._move
            m['t'] = min(m['t'] + dt, m['total'])
            s, sd = self._move_profile(m['t'])
            self.q = m['q0'] + m['dir'] * s
            self.qd = m['dir'] * sd
            if m['t'] >= m['total']:
                self.q = m['q0'] + m['dir'] * m['lead']
                self.qd = np.zeros(6)
                self._move = None
                self.mode = self.IDLE
        else:
            self.qd = np.zeros(6)
        # Joint limits: clamp and stop the joint that hit its limit.
        below, above = self.q < self.lower, self.q > self.upper
        if np.any(below) or np.any(above):
            self.q = np.clip(self.q, self.lower, self.upper)
            self.qd[below | above] = 0.0
        self.qdd = (self.qd - qd_prev) / dt
        return self.q, self.qd, self.qdd


__all__ = ['JointController']
