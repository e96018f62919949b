"""Safety limits applied where joint-speed commands are produced (pure numpy, no ROS).

Joint vectors are in JOINT_NAMES order [rad, rad/s]; Cartesian points are in ``base_link`` [m].
Every function rejects non-finite input (or non-positive limits / time steps) by returning zeros
of the expected shape (a stop), never a partly computed value. Velocity-shaping functions scale
the whole joint-speed vector instead of clipping joints one by one, so the commanded direction in
joint space (and, to first order, the Cartesian direction of the tool) is kept: the arm slows down
along its path or stops, it never swerves.

Recommended order in a control cycle (see :func:`limit_joint_speed`): singularity slow-down ->
joint position margins -> joint speed limits -> acceleration limit.

:func:`limit_joint_speed` and :func:`decelerate_to_rest` run every control cycle. For the usual
input (six finite floats, a validated :class:`Limits`) they take a scalar-``math`` path that does
the same floating-point operations in the same order as the numpy functions (numpy's per-call
overhead dominates on 6-vectors: ~50 us against ~8 us); anything else goes through the numpy
functions, which define the semantics. test_safety_fast_path.py checks that both agree exactly.
"""

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

N_JOINTS = 6


def _vec(x, n=None) -> Optional[np.ndarray]:
    """float copy of x as a 1-D array if it is finite (and of length n), else None."""
    try:
        a = np.array(x, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if a.size == 0 or (n is not None and a.size != n) or not np.isfinite(a).all():
        return None
    return a


def _limit(x, n) -> Optional[np.ndarray]:
    """A scalar or n-vector limit broadcast to n, or None if not finite and strictly positive."""
    try:
        a = np.array(x, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if a.size == 1:
        a = np.full(n, a[0])
    if a.size != n or not np.isfinite(a).all() or (a <= 0.0).any():
        return None
    return a


def _bounds(x, n) -> Optional[np.ndarray]:
    """A finite scalar or n-vector broadcast to n, else None."""
    a = _vec(x)
    if a is None:
        return None
    if a.size == 1:
        return np.full(n, a[0])
    return a if a.size == n else None


def _positive(x) -> bool:
    try:
        return math.isfinite(x) and x > 0.0
    except TypeError:
        return False


def _floats6(x) -> Optional[list]:
    """x as a list of 6 Python floats if it is a float64 array of shape (6,) or a list/tuple of 6
    ints/floats whose sum is finite (so every element is), else None: the caller then takes the
    generic numpy path, which handles (and rejects) everything else."""
    t = type(x)
    if t is np.ndarray:
        if x.shape != (N_JOINTS,) or x.dtype != np.float64:
            return None
        v = x.tolist()
    elif (t is list or t is tuple) and len(x) == N_JOINTS:
        try:
            v = [float(e) for e in x if isinstance(e, (float, int))]
        except OverflowError:
            return None
        if len(v) != N_JOINTS:
            return None
    else:
        return None
    if not math.isfinite(v[0] + v[1] + v[2] + v[3] + v[4] + v[5]):
        return None
    return v


def is_finite_vector(v, size: Optional[int] = None) -> bool:
    """True if v is a non-empty 1-D sequence of finite numbers (of length `size` if given)."""
    return _vec(v, size) is not None


def scale_joint_velocity(qd, qd_max) -> Tuple[np.ndarray, float]:
    """Scale the whole joint-speed vector qd [rad/s] so that |qd_i| <= qd_max_i (scalar or
    per-joint [rad/s]). Returns (qd_scaled, scale) with scale in [0, 1]; non-finite input or a
    non-positive limit gives (zeros, 0.0)."""
    v = _vec(qd)
    n = N_JOINTS if v is None else v.size
    lim = _limit(qd_max, n)
    if v is None or lim is None:
        return np.zeros(n), 0.0
    ratio = np.max(np.abs(v) / lim)
    if ratio <= 1.0:
        return v, 1.0
    scale = 1.0 / float(ratio)
    return v * scale, scale


def limit_acceleration(qd_cmd, qd_prev, a_max, dt) -> np.ndarray:
    """Joint speed [rad/s] moved from qd_prev towards qd_cmd by at most a_max_i * dt on each joint
    (a_max scalar or per-joint [rad/s^2], dt [s]); the change vector is scaled as a whole so the
    speed stays on the segment qd_prev -> qd_cmd. Non-finite input gives zeros."""
    c = _vec(qd_cmd)
    n = N_JOINTS if c is None else c.size
    p = _vec(qd_prev, n)
    lim = _limit(a_max, n)
    if c is None or p is None or lim is None or not _positive(dt):
        return np.zeros(n)
    delta = c - p
    ratio = np.max(np.abs(delta) / (lim * dt))
    if ratio <= 1.0:
        return c
    return p + delta / ratio


def joint_position_margin(q, qd, q_min, q_max, margin, dt, a_max=None) -> np.ndarray:
    """Joint speed [rad/s] that never drives a joint into the band `margin` [rad] inside its
    limits q_min/q_max [rad] (scalars or per-joint) within one step dt [s].

    For each joint moving towards a limit the allowed speed is (distance to the band) / dt, 0
    inside the band (moving away is always allowed); with a_max [rad/s^2] it is also capped by the
    discrete braking speed (about sqrt(2 a_max d)) so the joint can stop before the band while
    decelerating at a_max. The whole vector is scaled by the tightest joint (direction kept).
    Non-finite input gives zeros.
    """
    qv = _vec(q)
    n = N_JOINTS if qv is None else qv.size
    v = _vec(qd, n)
    lo = _bounds(q_min, n)
    hi = _bounds(q_max, n)
    try:
        m_ok = math.isfinite(margin) and margin >= 0.0
    except TypeError:
        m_ok = False
    if qv is None or v is None or lo is None or hi is None or not m_ok or not _positive(dt):
        return np.zeros(n)
    lo_band = lo + margin
    hi_band = hi - margin
    if (lo_band > hi_band).any():
        return np.zeros(n)
    acc = None if a_max is None else _limit(a_max, n)
    if a_max is not None and acc is None:
        return np.zeros(n)
    # Distance left before the band in the direction of motion (<= 0: already in it).
    dist = np.where(v > 0.0, hi_band - qv, np.where(v < 0.0, qv - lo_band, np.inf))
    dist = np.maximum(dist, 0.0)
    allowed = dist / dt
    if acc is not None:
        # Braking v, v - a dt, v - 2 a dt, ... (this step included) covers at most
        # (v + a dt/2)^2 / (2a); the largest v for which that fits in dist:
        h = 0.5 * acc * dt
        allowed = np.minimum(allowed, np.maximum(np.sqrt(2.0 * acc * dist) - h, 0.0))
    speed = np.abs(v)
    moving = speed > 0.0
    if not moving.any():
        return v
    scale = min(1.0, float(np.min(allowed[moving] / speed[moving])))
    return v * scale


@dataclass(frozen=True)
class WorkspaceBox:
    """Axis-aligned box [m] in ``base_link`` that a tool point must stay inside; z_min is the
    table top, a floor the gripper never goes below. Clamp the lowest point of the gripper (its
    TCP / fingertips), or the tool0 origin with z_min raised by the gripper length."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_min: float
    z_max: float

    def __post_init__(self):
        vals = (self.x_min, self.x_max, self.y_min, self.y_max, self.z_min, self.z_max)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals):
            raise ValueError('WorkspaceBox bounds must be finite numbers [m], got %r' % (vals,))
        for name, a, b in (('x', self.x_min, self.x_max), ('y', self.y_min, self.y_max), ('z', self.z_min, self.z_max)):
            if a > b:
                raise ValueError('WorkspaceBox: %s_min (%g) > %s_max (%g)' % (name, a, name, b))

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.x_min, self.y_min, self.z_min])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.x_max, self.y_max, self.z_max])

    def contains(self, p) -> bool:
        """True if the point p (base_link, m) is finite and inside the box (bounds included)."""
        v = _vec(p, 3)
        return v is not None and bool(((v >= self.lower) & (v <= self.upper)).all())

    def clamp(self, p) -> Tuple[np.ndarray, bool]:
        """(p clamped into the box, hit) for a point p (base_link, m); hit is True if p was outside.
        A non-finite or malformed p gives (zeros(3), True): callers must treat hit as 'do not
        follow this target' when the input was not finite (check with is_finite_vector)."""
        v = _vec(p, 3)
        if v is None:
            return np.zeros(3), True
        c = np.minimum(np.maximum(v, self.lower), self.upper)
        return c, bool((c != v).any())


def singularity_scale(manipulability, w_stop, w_slow) -> float:
    """Speed factor in [0, 1] from the manipulability w (see ur5_kinematics.manipulability):
    0 at or below w_stop, 1 at or above w_slow, a smooth (C1) ramp in between. Non-finite input or
    w_stop >= w_slow gives 0.0."""
    try:
        w, lo, hi = float(manipulability), float(w_stop), float(w_slow)
    except (TypeError, ValueError):
        return 0.0
    if not (math.isfinite(w) and math.isfinite(lo) and math.isfinite(hi)) or lo >= hi or lo < 0.0:
        return 0.0
    if w <= lo:
        return 0.0
    if w >= hi:
        return 1.0
    s = (w - lo) / (hi - lo)
    return s * s * (3.0 - 2.0 * s)


def decelerate_to_rest(qd_prev, a_max, dt) -> np.ndarray:
    """Next joint speed [rad/s] on a straight ramp from qd_prev to zero that respects a_max
    [rad/s^2] (scalar or per-joint) on every joint with all joints stopping together (direction
    kept); use when the hand is lost. Non-finite input gives zeros (an immediate stop)."""
    p = _floats6(qd_prev)
    if p is not None and _positive(dt):
        if type(a_max) is float:
            lim = [a_max] * N_JOINTS if math.isfinite(a_max) else None
        else:
            lim = _floats6(a_max)
        if lim is not None and min(lim) > 0.0:
            # scalar path: the numpy code below, operation for operation
            t_stop = max([abs(p[i]) / lim[i] for i in range(N_JOINTS)])
            if t_stop <= dt:
                return np.zeros(N_JOINTS)
            k = 1.0 - dt / t_stop
            return np.array([x * k for x in p])
    return _decelerate_to_rest_numpy(qd_prev, a_max, dt)


def _decelerate_to_rest_numpy(qd_prev, a_max, dt) -> np.ndarray:
    """decelerate_to_rest for any input (numpy)."""
    p = _vec(qd_prev)
    n = N_JOINTS if p is None else p.size
    lim = _limit(a_max, n)
    if p is None or lim is None or not _positive(dt):
        return np.zeros(n)
    t_stop = float(np.max(np.abs(p) / lim))  # time to rest at the limit of the worst joint
    if t_stop <= dt:
        return np.zeros(n)
    return p * (1.0 - dt / t_stop)


def _six(values):
    return tuple(float(v) for v in values)


@dataclass(frozen=True)
class Limits:
    """UR5 limits for the control path (ur_controller.md §4.4, §6.5).

    qd_max: joint speed [rad/s]; pi on every joint (UR5/CB3 manual, URD-n joint_limits.yaml;
        URD-k allows 3.15/3.2).
    a_max: joint acceleration [rad/s^2]; UR does not publish limits, these are the kinetic MoveIt
        values (3.15/3.2), far below the controller's own, which caused safety stops when exceeded.
    q_min/q_max: joint position [rad]; +-2 pi, elbow +-pi (URD-k, joint_limited=false).
    q_margin: band [rad] inside the position limits that commands never drive into.
    """

    qd_max: Tuple[float, ...] = (math.pi,) * 6
    a_max: Tuple[float, ...] = (3.15, 3.15, 3.15, 3.2, 3.2, 3.2)
    q_min: Tuple[float, ...] = (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi)
    q_max: Tuple[float, ...] = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
    q_margin: float = 0.1
    w_stop: float = 1e-4  # manipulability at which motion stops (see manipulability)
    w_slow: float = 1e-3  # manipulability below which motion slows down

    def __post_init__(self):
        for name in ('qd_max', 'a_max', 'q_min', 'q_max'):
            object.__setattr__(self, name, _six(getattr(self, name)))
        self.validate()
        # Constants of the scalar path of limit_joint_speed (not fields: no effect on eq/repr).
        m = self.q_margin
        object.__setattr__(
            self,
            '_fast',
            (
                self.qd_max,
                self.a_max,
                tuple(lo + m for lo in self.q_min),
                tuple(hi - m for hi in self.q_max),
                tuple(0.5 * a for a in self.a_max),
                tuple(2.0 * a for a in self.a_max),
            ),
        )

    def validate(self):
        """Raise ValueError naming the first bad field."""
        for name in ('qd_max', 'a_max', 'q_min', 'q_max'):
            v = getattr(self, name)
            if len(v) != N_JOINTS or not all(math.isfinite(x) for x in v):
                raise ValueError('Limits.%s must be %d finite numbers, got %r' % (name, N_JOINTS, v))
        for name in ('qd_max', 'a_max'):
            if min(getattr(self, name)) <= 0.0:
                raise ValueError('Limits.%s must be > 0, got %r' % (name, getattr(self, name)))
        if not (math.isfinite(self.q_margin) and self.q_margin >= 0.0):
            raise ValueError('Limits.q_margin must be >= 0 rad, got %r' % (self.q_margin,))
        for i in range(N_JOINTS):
            if self.q_min[i] + self.q_margin >= self.q_max[i] - self.q_margin:
                raise ValueError('Limits.q_min/q_max: joint %d range is empty after q_margin' % i)
        if not (math.isfinite(self.w_stop) and math.isfinite(self.w_slow) and 0.0 <= self.w_stop < self.w_slow):
            raise ValueError(
                'Limits.w_stop/w_slow must satisfy 0 <= w_stop < w_slow, got %r, %r' % (self.w_stop, self.w_slow)
            )


@dataclass
class LimitReport:
    """What limit_joint_speed did (for logging/diagnostics)."""

    singularity: float = 1.0  # singularity_scale factor applied
    margin: float = 1.0  # factor from joint_position_margin
    velocity: float = 1.0  # factor from scale_joint_velocity
    accel_limited: bool = False
    rejected: bool = False  # non-finite input: zeros were returned


def limit_joint_speed(qd_cmd, q, qd_prev, limits: Limits, dt, manipulability=None):
    """All joint-space limits in the recommended order. Returns (qd [rad/s], LimitReport).

    qd_cmd: desired joint speed [rad/s]; q: current joints [rad]; qd_prev: last command sent
    [rad/s]; dt: control period [s]; manipulability: at q (None skips the slow-down).
    Non-finite qd_cmd/q/dt gives a deceleration to rest from qd_prev (zeros if that is not
    finite either), reported as rejected.
    """
    fast = getattr(limits, '_fast', None) if isinstance(limits, Limits) else None
    if fast is not None and _positive(dt):
        c, qv, p = _floats6(qd_cmd), _floats6(q), _floats6(qd_prev)
        if c is not None and qv is not None and p is not None:
            try:
                return _limit_joint_speed_scalar(c, qv, p, limits, fast, dt, manipulability)
            except ZeroDivisionError:  # a_max * dt underflowed to 0: let numpy decide
                pass
    return _limit_joint_speed_numpy(qd_cmd, q, qd_prev, limits, dt, manipulability)


def _limit_joint_speed_scalar(c, q, p, limits, fast, dt, manipulability):
    """limit_joint_speed on 6 finite floats each and dt > 0: the numpy path's operations in the
    same order on Python floats (np.maximum(a, b) is `a if a > b else b`, np.minimum likewise)."""
    qd_max, a_max, lo_band, hi_band, half_a, two_a = fast
    rep = LimitReport()
    rng = range(N_JOINTS)
    if manipulability is not None:
        rep.singularity = s = singularity_scale(manipulability, limits.w_stop, limits.w_slow)
        c = [x * s for x in c]
    # joint_position_margin (with a_max)
    scale = None
    for i in rng:
        v = c[i]
        if v > 0.0:
            d = hi_band[i] - q[i]
        elif v < 0.0:
            d = q[i] - lo_band[i]
        else:
            continue  # not moving: never limits the scale
        d = d if d > 0.0 else 0.0
        allowed = d / dt
        brake = math.sqrt(two_a[i] * d) - half_a[i] * dt
        brake = brake if brake > 0.0 else 0.0
        allowed = allowed if allowed < brake else brake
        r = allowed / abs(v)
        scale = r if scale is None or r < scale else scale
    if scale is not None:
        scale = min(1.0, scale)
        m = [x * scale for x in c]
    else:
        m = c
    nc = max([abs(x) for x in c])
    rep.margin = max([abs(x) for x in m]) / nc if nc > 0.0 else 1.0
    # scale_joint_velocity
    ratio = max([abs(m[i]) / qd_max[i] for i in rng])
    if ratio <= 1.0:
        v = m
    else:
        rep.velocity = k = 1.0 / ratio
        v = [x * k for x in m]
    # limit_acceleration
    delta = [v[i] - p[i] for i in rng]
    ratio = max([abs(delta[i]) / (a_max[i] * dt) for i in rng])
    if ratio <= 1.0:
        out = v
    else:
        out = [p[i] + delta[i] / ratio for i in rng]
        rep.accel_limited = out != v
    return np.array(out), rep


def _limit_joint_speed_numpy(qd_cmd, q, qd_prev, limits: Limits, dt, manipulability=None):
    """limit_joint_speed composed of the public numpy functions (any input)."""
    rep = LimitReport()
    prev = _vec(qd_prev, N_JOINTS)
    cmd = _vec(qd_cmd, N_JOINTS)
    if cmd is None or _vec(q, N_JOINTS) is None or not _positive(dt):
        rep.rejected = True
        if prev is None or not _positive(dt):
            return np.zeros(N_JOINTS), rep
        return decelerate_to_rest(prev, limits.a_max, dt), rep
    if prev is None:
        prev = np.zeros(N_JOINTS)
    if manipulability is not None:
        rep.singularity = singularity_scale(manipulability, limits.w_stop, limits.w_slow)
        cmd = cmd * rep.singularity
    m = joint_position_margin(q, cmd, limits.q_min, limits.q_max, limits.q_margin, dt, limits.a_max)
    nc = float(np.max(np.abs(cmd)))
    rep.margin = float(np.max(np.abs(m))) / nc if nc > 0.0 else 1.0
    v, rep.velocity = scale_joint_velocity(m, limits.qd_max)
    out = limit_acceleration(v, prev, limits.a_max, dt)
    rep.accel_limited = not np.array_equal(out, v)
    return out, rep


__all__ = [
    'Limits',
    'LimitReport',
    'WorkspaceBox',
    'is_finite_vector',
    'scale_joint_velocity',
    'limit_acceleration',
    'joint_position_margin',
    'singularity_scale',
    'decelerate_to_rest',
    'limit_joint_speed',
]
