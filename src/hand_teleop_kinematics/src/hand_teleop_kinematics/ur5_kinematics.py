"""UR5 forward kinematics, closed-form (Hawkins-style) analytic inverse, Jacobian and manipulability.

Pure Python/numpy, no ROS. Frames (REP 103 / ROS-Industrial):
  * ``base_link`` -- REP-103 robot base, X forward. **All public poses are base_link -> tool0.**
  * ``base``      -- the UR controller's Base frame (= DH frame 0) = base_link rotated pi about z.
                     The controller's TCP pose (RTDE/realtime ``tool_vector``) is base -> tool0.
                     Convert with :func:`base_to_base_link` / :func:`base_link_to_base`.
  * ``tool0``     -- the flange frame (all-zero TCP; DH frame 6, z out of the flange).
Model: standard DH with theta_i = q_i, UR5 numbers from urcontrol.conf (ur_controller.md §4.1).

The inverse follows the structure of Hawkins' closed form (q1 from the wrist point, 2 branches; q5,
2 branches; q6 from q1, q5; the planar 3R chain q2, q3, q4 with elbow up/down): up to 8 solutions.
Two numerical changes keep it accurate to ~1e-13 right up to the wrist singularity: q5 comes
from atan2 of the flange axis (not acos), and q2+q3+q4 is fitted to two rotation columns.
Branch index = 4*i_shoulder + 2*i_wrist + i_elbow, each i in {0, 1}:
  i_shoulder 0: q1 = phi + asin(d4/r); 1: q1 = phi + pi - asin(d4/r) (phi = atan2 of the wrist point)
  i_wrist    0: q5 = +acos(.);          1: q5 = -acos(.)
  i_elbow    0: q3 = +acos(.);          1: q3 = -acos(.)
Hot paths use scalar ``math`` on Python floats: for 6 dof it is several times faster than numpy.
"""

import math
from typing import NamedTuple, Optional, Sequence

import numpy as np

from hand_teleop_kinematics.ur5_model import DH_A, DH_D, JOINT_NAMES, dh_link

# The non-zero UR5 DH lengths [m] by name (ur5_model holds the table; alpha = pi/2, 0, 0, pi/2, -pi/2, 0).
D1, A2, A3, D4, D5, D6 = DH_D[0], DH_A[1], DH_A[2], DH_D[3], DH_D[4], DH_D[5]

TWO_PI = 2.0 * math.pi
PI = math.pi

# base_link -> base (and base -> base_link): rotation pi about z.
T_BASE_LINK_BASE = np.array([[-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

# Status strings of IKResult.
OK = 'ok'
UNREACHABLE = 'unreachable'
SINGULAR_SHOULDER = 'singular_shoulder'
SINGULAR_WRIST = 'singular_wrist'
SINGULAR_ELBOW = 'singular_elbow'
STATUSES = (OK, UNREACHABLE, SINGULAR_SHOULDER, SINGULAR_WRIST, SINGULAR_ELBOW)

# Default singularity bands used by inverse_nearest (see singularity_measures for the quantities).
SHOULDER_TOL = 1e-3  # [m] horizontal distance of the wrist point from the shoulder singular plane
WRIST_TOL = 1e-3  # [-] |sin q5|
ELBOW_TOL = 1e-3  # [-] |sin q3|
# Rounding slack: arguments of acos/asin this far beyond +-1 are snapped (targets exactly at a
# boundary stay solvable); further out the branch does not exist.
_SNAP = 1e-10
_ORTHO_TOL = 1e-6  # rotation part of a target must be orthonormal to this (else 'unreachable')


class IKResult(NamedTuple):
    """Result of :func:`inverse_nearest`.

    q: joint angles [rad] (6,), only when status == 'ok', else None.
    status: one of STATUSES. 'unreachable' also covers non-finite or non-rigid targets, and
        solutions that do not fit the joint limits.
    branch: branch index 0..7 of the chosen solution (also reported for the singular statuses),
        -1 when there is no solution.
    """

    q: Optional[np.ndarray]
    status: str
    branch: int


def _wrap(a: float) -> float:
    """Angle [rad] wrapped to (-pi, pi]."""
    a = math.remainder(a, TWO_PI)
    if a <= -PI:
        a += TWO_PI
    return a


def _q6(q):
    """Validate and convert a joint vector to a sequence of 6 floats; raises ValueError."""
    if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (6,):
        q = q.tolist()  # already Python floats (the control loop's case)
    else:
        if isinstance(q, np.ndarray):
            q = q.tolist()
        if len(q) != 6:
            raise ValueError('joint vector must have 6 elements, got %d' % len(q))
        q = tuple(float(v) for v in q)
    if not math.isfinite(q[0] + q[1] + q[2] + q[3] + q[4] + q[5]):
        raise ValueError('joint vector must be finite, got %r' % (q,))
    return q


def _fk_rows(q):
    """DH base -> tool0 as 12 floats (rows of the 3x4 upper part). q: 6 floats."""
    q1, q2, q3, q4, q5, q6 = q
    s1, c1 = math.sin(q1), math.cos(q1)
    s5, c5 = math.sin(q5), math.cos(q5)
    s6, c6 = math.sin(q6), math.cos(q6)
    q23 = q2 + q3
    q234 = q23 + q4
    s234, c234 = math.sin(q234), math.cos(q234)
    # Frame 1 -> tool0 (T26 in DH frame 1 coordinates; row 3 is along the joint-2 axis).
    c5c6, c5s6 = c5 * c6, c5 * s6
    r1 = (c234 * c5c6 - s234 * s6, -c234 * c5s6 - s234 * c6, -c234 * s5)
    r2 = (s234 * c5c6 + c234 * s6, -s234 * c5s6 + c234 * c6, -s234 * s5)
    r3 = (s5 * c6, -s5 * s6, c5)
    x = A2 * math.cos(q2) + A3 * math.cos(q23)
    y = A2 * math.sin(q2) + A3 * math.sin(q23)
    tx = -c234 * s5 * D6 + s234 * D5 + x
    ty = -s234 * s5 * D6 - c234 * D5 + y
    tz = c5 * D6 + D4
    # Apply joint 1 (rotation [[c1,0,s1],[s1,0,-c1],[0,1,0]], offset d1 along z).
    return (
        c1 * r1[0] + s1 * r3[0],
        c1 * r1[1] + s1 * r3[1],
        c1 * r1[2] + s1 * r3[2],
        c1 * tx + s1 * tz,
        s1 * r1[0] - c1 * r3[0],
        s1 * r1[1] - c1 * r3[1],
        s1 * r1[2] - c1 * r3[2],
        s1 * tx - c1 * tz,
        r2[0],
        r2[1],
        r2[2],
        ty + D1,
    )


def forward_base(q: Sequence[float]) -> np.ndarray:
    """4x4 homogeneous transform UR controller ``base`` -> ``tool0`` for joints q [rad]."""
    r = _fk_rows(_q6(q))
    return np.array(r + (0.0, 0.0, 0.0, 1.0)).reshape(4, 4)


def forward(q: Sequence[float]) -> np.ndarray:
    """4x4 homogeneous transform ``base_link`` -> ``tool0`` for joints q [rad] (raises ValueError
    on a wrong length or non-finite values)."""
    r = _fk_rows(_q6(q))
    # base_link = Rz(pi) * base: negate the x and y rows.
    return np.array(
        (-r[0], -r[1], -r[2], -r[3], -r[4], -r[5], -r[6], -r[7], r[8], r[9], r[10], r[11], 0.0, 0.0, 0.0, 1.0)
    ).reshape(4, 4)


def base_to_base_link(T) -> np.ndarray:
    """A 4x4 pose expressed in the UR ``base`` frame -> the same pose in ``base_link``."""
    T = np.array(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError('expected a 4x4 transform, got shape %s' % (T.shape,))
    T[0:2, :] *= -1.0
    return T


def base_link_to_base(T) -> np.ndarray:
    """A 4x4 pose expressed in ROS ``base_link`` -> the same pose in the UR ``base`` frame."""
    return base_to_base_link(T)  # Rz(pi) is its own inverse


def _target_base_rows(T):
    """base_link target -> the 12 DH-base floats (nx ox ax px / ny oy ay py / nz oz az pz), or None
    when the target is not a finite rigid transform."""
    if isinstance(T, np.ndarray):
        if T.shape != (4, 4):
            raise ValueError('expected a 4x4 transform, got shape %s' % (T.shape,))
        T = T.tolist()
    (nx, ox, ax, px), (ny, oy, ay, py), (nz, oz, az, pz) = T[0], T[1], T[2]
    if not math.isfinite(nx + ox + ax + px + ny + oy + ay + py + nz + oz + az + pz):
        return None
    # Orthonormal, right-handed rotation (o = a x n checks handedness and orthogonality together).
    if (
        abs(nx * nx + ny * ny + nz * nz - 1.0) > _ORTHO_TOL
        or abs(ax * ax + ay * ay + az * az - 1.0) > _ORTHO_TOL
        or abs(nx * ax + ny * ay + nz * az) > _ORTHO_TOL
        or abs(ay * nz - az * ny - ox) > _ORTHO_TOL
        or abs(az * nx - ax * nz - oy) > _ORTHO_TOL
        or abs(ax * ny - ay * nx - oz) > _ORTHO_TOL
    ):
        return None
    # base_link -> base: negate x and y rows.
    return (-nx, -ox, -ax, -px, -ny, -oy, -ay, -py, nz, oz, az, pz)


def _solve(r, q6_hint, select=None):
    """All analytic solutions for the DH-base target rows r.

    Returns (shoulder_distance [m], list of (branch, q1..q6, |s5|, |s3|)); the list is empty when
    the target is out of reach or inside the shoulder cylinder (shoulder_distance is -1 then).
    Angles are not wrapped (q2, q4 and q6 may be off by a multiple of 2 pi).

    With select = (ref, lo, hi) the list holds at most one entry, (solution, wrapped joints): the
    one inverse_nearest picks, i.e. the smallest (cost, branch index) over the solutions that fit
    the limits (_nearest_cost), which is what taking the first strictly better one in branch
    order gives. The shoulder branch with q1 nearer ref[0] is solved first (then the wrist branch
    nearer ref[4]), and a branch is not solved further when the q1 (plus q5) part of its cost
    alone already loses to the best so far: every part is >= its wrapped square difference and
    float sums of non-negative terms do not decrease, so such a branch could not have won.
    Usually 1-2 of the 8 solutions are solved; the result equals selecting from all of them.
    """
    nx, ox, ax, px, ny, oy, ay, py, nz, oz, az, pz = r
    # Wrist point (origin of DH frame 5) = flange pulled back by d6 along the flange z axis.
    wx = px - D6 * ax
    wy = py - D6 * ay
    wz = pz - D6 * az
    rr = wx * wx + wy * wy
    h2 = rr - D4 * D4
    if h2 < 0.0:
        if h2 < -_SNAP:
            return -1.0, []
        h2 = 0.0
    h = math.sqrt(h2)  # distance from the shoulder singular plane
    phi = math.atan2(wy, wx)
    dphi = math.atan2(D4, h)  # = asin(d4 / r)
    sols = []
    shoulders = ((0, phi + dphi), (1, phi + PI - dphi))
    if select is not None:
        ref, lo, hi = select
        remainder = math.remainder
        best = None
        best_cost, best_branch = math.inf, 8
        d0, d1 = remainder(shoulders[0][1] - ref[0], TWO_PI), remainder(shoulders[1][1] - ref[0], TWO_PI)
        lbs = (d0 * d0, d1 * d1)
        if lbs[1] < lbs[0]:
            shoulders = (shoulders[1], shoulders[0])
    for i1, q1 in shoulders:
        if select is not None:
            lb1 = lbs[i1]
            if lb1 > best_cost or (lb1 == best_cost and 4 * i1 > best_branch):
                continue
        s1, c1 = math.sin(q1), math.cos(q1)
        # q5 from the flange z axis in frame 1: (c1 ax + s1 ay, az, s1 ax - c1 ay) =
        # (-c234 s5, -s234 s5, c5). Hawkins' acos((s1 px - c1 py - d4)/d6) is the same angle
        # (given q1) but loses half the digits near q5 = 0; atan2 is exact to rounding.
        arow1 = c1 * ax + s1 * ay
        c5 = s1 * ax - c1 * ay
        q5p = math.atan2(math.sqrt(arow1 * arow1 + az * az), c5)
        # Horizontal in-plane wrist coordinate (= +-h) and its vertical coordinate.
        u = c1 * wx + s1 * wy
        v = wz - D1
        # Target rotation in DH frame 1 (T26): rows 1 and 3 of columns n and o (row 2 = nz, oz).
        nrow1 = c1 * nx + s1 * ny  # = c234 c5 c6 - s234 s6
        orow1 = c1 * ox + s1 * oy  # = -c234 c5 s6 - s234 c6
        nrow3 = s1 * nx - c1 * ny  # = s5 c6
        orow3 = s1 * ox - c1 * oy  # = -s5 s6
        wrists = ((0, q5p), (1, -q5p))
        if select is not None:
            e0, e1 = remainder(q5p - ref[4], TWO_PI), remainder(-q5p - ref[4], TWO_PI)
            lb5 = (lb1 + e0 * e0, lb1 + e1 * e1)
            if lb5[1] < lb5[0]:
                wrists = (wrists[1], wrists[0])
        for i5, q5 in wrists:
            if select is not None:
                lb = lb5[i5]
                if lb > best_cost or (lb == best_cost and 4 * i1 + 2 * i5 > best_branch):
                    continue
            s5 = math.sin(q5)
            as5 = abs(s5)
            if as5 > 1e-12:
                q6 = math.atan2(-orow3 / s5, nrow3 / s5)
            else:
                q6 = q6_hint  # axes 4 and 6 parallel: q6 is free, take it from the hint
            # (nrow1, nz) = Rz(q234) (c5 c6, s6) and (orow1, oz) = Rz(q234) (-c5 s6, c6): fit q234
            # to both columns. Unlike the third column (scaled by s5) this stays well conditioned
            # near the wrist singularity and keeps q234 consistent with the chosen q6.
            s6, c6 = math.sin(q6), math.cos(q6)
            ea, eb, fa, fb = c5 * c6, s6, -c5 * s6, c6
            q234 = math.atan2(ea * nz - eb * nrow1 + fa * oz - fb * orow1, ea * nrow1 + eb * nz + fa * orow1 + fb * oz)
            s234, c234 = math.sin(q234), math.cos(q234)
            x = u - s234 * D5
            y = v + c234 * D5
            c3 = (x * x + y * y - A2 * A2 - A3 * A3) / (2.0 * A2 * A3)
            if c3 > 1.0 or c3 < -1.0:
                if abs(c3) > 1.0 + _SNAP:
                    continue
                c3 = 1.0 if c3 > 0 else -1.0
            q3p = math.acos(c3)
            s3p = math.sin(q3p)
            for i3, q3, s3 in ((0, q3p, s3p), (1, -q3p, -s3p)):
                q2 = math.atan2(y, x) - math.atan2(A3 * s3, A2 + A3 * c3)
                q4 = q234 - q2 - q3
                sol = (4 * i1 + 2 * i5 + i3, q1, q2, q3, q4, q5, q6, as5, abs(s3))
                if select is None:
                    sols.append(sol)
                    continue
                cost, qs = _nearest_cost(sol, ref, lo, hi, best_cost, sol[0] > best_branch)
                if qs is not None:
                    best_cost, best_branch, best = cost, sol[0], (sol, qs)
    if select is not None:
        return h, ([] if best is None else [best])
    return h, sols


def _nearest_cost(s, ref, lo, hi, best_cost, tie_loses):
    """(cost, wrapped joints) of solution s against ref: every joint shifted by a multiple of
    2 pi to the value nearest ref within [lo, hi]; cost = sum of squared differences (in joint
    order). qs is None if a joint cannot fit or s does not beat best_cost: a larger cost, or an
    equal one when tie_loses (the partial sum is then returned)."""
    remainder = math.remainder
    cost = 0.0
    qs = [0.0] * 6
    for j in range(6):
        rj = ref[j]
        d = remainder(s[j + 1] - rj, TWO_PI)  # in [-pi, pi]
        w = rj + d
        if w > hi[j]:
            w -= TWO_PI
            if w < lo[j]:
                return cost, None
            d -= TWO_PI
        elif w < lo[j]:
            w += TWO_PI
            if w > hi[j]:
                return cost, None
            d += TWO_PI
        qs[j] = w
        cost += d * d
        if cost > best_cost or (tie_loses and cost == best_cost):
            return cost, None
    return cost, qs


def inverse_branches(T, q6_des: float = 0.0):
    """All analytic solutions of a ``base_link`` -> ``tool0`` target with their branch indices.

    Returns (branches (N,) int array, solutions (N, 6) array wrapped to (-pi, pi]). At the wrist
    singularity (sin q5 = 0) q6 is set to q6_des [rad]; at singularities branches coincide.
    """
    r = _target_base_rows(T)
    if r is None:
        return np.zeros(0, dtype=int), np.zeros((0, 6))
    _, sols = _solve(r, float(q6_des))
    if not sols:
        return np.zeros(0, dtype=int), np.zeros((0, 6))
    br = np.array([s[0] for s in sols], dtype=int)
    q = np.array([[_wrap(a) for a in s[1:7]] for s in sols])
    return br, q


def inverse_all(T, q6_des: float = 0.0) -> np.ndarray:
    """All analytic solutions (N, 6), N in 0..8, of a ``base_link`` -> ``tool0`` target T (4x4),
    each joint wrapped to (-pi, pi], rows ordered by branch index. Empty (0, 6) when unreachable."""
    return inverse_branches(T, q6_des)[1]


_NOTHING = object()
_limits_cache = (_NOTHING, _NOTHING, None)  # (lo, hi, converted) of the last tuple limits


def _limits6(joint_limits):
    global _limits_cache
    lo, hi = joint_limits
    c_lo, c_hi, conv = _limits_cache
    if lo is c_lo and hi is c_hi:
        return conv  # the same (immutable) tuples as last call
    if type(lo) is tuple and type(hi) is tuple:
        conv = _limits6_convert(lo, hi)
        _limits_cache = (lo, hi, conv)
        return conv
    return _limits6_convert(lo, hi)


def _limits6_convert(lo, hi):
    lo = [float(lo)] * 6 if np.ndim(lo) == 0 else [float(v) for v in lo]
    hi = [float(hi)] * 6 if np.ndim(hi) == 0 else [float(v) for v in hi]
    if len(lo) != 6 or len(hi) != 6:
        raise ValueError('joint_limits must be (lo, hi) with scalars or 6-vectors')
    return lo, hi


_DEFAULT_ARG = (-TWO_PI, TWO_PI)
_DEFAULT_LIMITS = ((-TWO_PI,) * 6, (TWO_PI,) * 6)


def inverse_nearest(
    T,
    q_ref,
    joint_limits=_DEFAULT_ARG,
    *,
    shoulder_tol: float = SHOULDER_TOL,
    wrist_tol: float = WRIST_TOL,
    elbow_tol: float = ELBOW_TOL,
) -> IKResult:
    """The solution of target T (4x4 ``base_link`` -> ``tool0``) nearest q_ref [rad].

    Every joint of every branch is shifted by a multiple of 2 pi to the value nearest q_ref that
    lies within joint_limits = (lo, hi) [rad] (scalars or 6-vectors, inclusive); branches with a
    joint that cannot fit are dropped. Nearest = smallest sum of squared joint differences. At the
    wrist singularity q6 is taken from q_ref. The chosen solution is then checked against the
    singular bands (shoulder_tol [m]: distance of the wrist point from the shoulder singular plane;
    wrist_tol: |sin q5|; elbow_tol: |sin q3|); inside a band the status names the singularity and
    q is None, so a caller never follows a jump through a singular configuration.
    Non-finite or non-rigid T, or non-finite q_ref, give 'unreachable'.
    """
    r = _target_base_rows(T)
    if isinstance(q_ref, np.ndarray):
        q_ref = q_ref.tolist()
    if len(q_ref) != 6:
        raise ValueError('q_ref must have 6 elements')
    ref = [float(v) for v in q_ref]
    if r is None or not math.isfinite(ref[0] + ref[1] + ref[2] + ref[3] + ref[4] + ref[5]):
        return IKResult(None, UNREACHABLE, -1)
    lo, hi = _DEFAULT_LIMITS if joint_limits is _DEFAULT_ARG else _limits6(joint_limits)
    h, best = _solve(r, ref[5], (ref, lo, hi))
    if not best:
        return IKResult(None, UNREACHABLE, -1)
    s, qs = best[0]
    branch = s[0]
    if h < shoulder_tol:
        return IKResult(None, SINGULAR_SHOULDER, branch)
    if s[7] < wrist_tol:
        return IKResult(None, SINGULAR_WRIST, branch)
    if s[8] < elbow_tol:
        return IKResult(None, SINGULAR_ELBOW, branch)
    return IKResult(np.array(qs), OK, branch)


def singularity_measures(q: Sequence[float]):
    """(shoulder [m], wrist, elbow) distances from the three UR5 singularities at joints q [rad]:
    shoulder = |horizontal distance of the wrist point from the plane through the base axis that is
    normal to the joint-2 axis|, wrist = |sin q5|, elbow = |sin q3|. |det J| equals
    |a2 a3| * elbow * wrist * shoulder."""
    q1, q2, q3, q4, q5, q6 = _q6(q)
    shoulder = abs(A2 * math.cos(q2) + A3 * math.cos(q2 + q3) + D5 * math.sin(q2 + q3 + q4))
    return shoulder, abs(math.sin(q5)), abs(math.sin(q3))


def _frames_base(q):
    """Joint axes z_i and origins o_i (i = 0..5, the frame before joint i+1) and the flange
    position, all in the DH base frame."""
    T = np.eye(4)
    zs, os_ = [], []
    for i in range(6):
        zs.append(T[:3, 2].copy())
        os_.append(T[:3, 3].copy())
        T = T @ dh_link(i, q[i])
    return np.array(zs), np.array(os_), T


def _jacobian_columns(q):
    """The 6 Jacobian columns (vx, vy, vz, wx, wy, wz) in base_link as tuples, q: 6 floats.
    Closed form of the DH chain (the generic chain is _frames_base). In the DH base frame:
    z0 = (0, 0, 1); joints 2-4 share the axis z1 = (s1, -c1, 0); z4, z5 as in _fk_rows."""
    q1, q2, q3, q4, q5, _ = q
    s1, c1 = math.sin(q1), math.cos(q1)
    s5, c5 = math.sin(q5), math.cos(q5)
    q23 = q2 + q3
    q234 = q23 + q4
    s234, c234 = math.sin(q234), math.cos(q234)
    r2 = A2 * math.cos(q2)  # horizontal reach of o2 (in the arm plane)
    r3 = r2 + A3 * math.cos(q23)  # ... of o3
    z2_ = D1 + A2 * math.sin(q2)  # heights of o2, o3
    z3_ = z2_ + A3 * math.sin(q23)
    # joint axes z_i and origins o_i (frame before joint i+1), DH base frame
    z1x, z1y = s1, -c1
    z4x, z4y, z4z = c1 * s234, s1 * s234, -c234
    u5, w5 = -s5 * c234, c5  # z5 in frame 1 (x1, z1 parts); its base z = -s5 s234
    z5x, z5y, z5z = c1 * u5 + s1 * w5, s1 * u5 - c1 * w5, -s5 * s234
    o3x, o3y, o3z = c1 * r3, s1 * r3, z3_
    o4x, o4y, o4z = o3x + D4 * z1x, o3y + D4 * z1y, o3z
    o5x, o5y, o5z = o4x + D5 * z4x, o4y + D5 * z4y, o4z + D5 * z4z
    px, py, pz = o5x + D6 * z5x, o5y + D6 * z5y, o5z + D6 * z5z
    # linear part z_i x (p - o_i); z1 = z2 = z3 has no z component
    d1z = pz - D1
    d2x, d2y, d2z = px - c1 * r2, py - s1 * r2, pz - z2_
    d3x, d3y, d3z = px - o3x, py - o3y, pz - o3z
    d4x, d4y, d4z = px - o4x, py - o4y, pz - o4z
    d5x, d5y, d5z = px - o5x, py - o5y, pz - o5z
    # base -> base_link: negate x and y of both the linear and the angular parts.
    return (
        (py, -px, 0.0, 0.0, 0.0, 1.0),
        (-(z1y * d1z), z1x * d1z, z1x * py - z1y * px, -z1x, -z1y, 0.0),
        (-(z1y * d2z), z1x * d2z, z1x * d2y - z1y * d2x, -z1x, -z1y, 0.0),
        (-(z1y * d3z), z1x * d3z, z1x * d3y - z1y * d3x, -z1x, -z1y, 0.0),
        (-(z4y * d4z - z4z * d4y), -(z4z * d4x - z4x * d4z), z4x * d4y - z4y * d4x, -z4x, -z4y, z4z),
        (-(z5y * d5z - z5z * d5y), -(z5z * d5x - z5x * d5z), z5x * d5y - z5y * d5x, -z5x, -z5y, z5z),
    )


def jacobian(q: Sequence[float]) -> np.ndarray:
    """6x6 geometric Jacobian of the ``tool0`` origin in ``base_link``: rows 0-2 linear velocity
    [m/s per rad/s], rows 3-5 angular velocity [rad/s per rad/s]."""
    return np.array(_jacobian_columns(_q6(q))).T


def twist(q: Sequence[float], qd: Sequence[float]) -> np.ndarray:
    """jacobian(q) @ qd without forming the matrix: ``tool0`` twist in ``base_link``, (6,) =
    linear [m/s] then angular [rad/s] velocity, for joints q [rad] and joint speeds qd [rad/s]."""
    cols = _jacobian_columns(_q6(q))
    w = _q6(qd)
    return np.array(
        [
            cols[0][i] * w[0]
            + cols[1][i] * w[1]
            + cols[2][i] * w[2]
            + cols[3][i] * w[3]
            + cols[4][i] * w[4]
            + cols[5][i] * w[5]
            for i in range(6)
        ]
    )


def _jacobian_chain(q: Sequence[float]) -> np.ndarray:
    """The same Jacobian from the generic DH chain (reference for the tests)."""
    zs, os_, T = _frames_base(_q6(q))
    p = T[:3, 3]
    J = np.empty((6, 6))
    J[:3, :] = np.cross(zs, p - os_).T
    J[3:, :] = zs.T
    J[[0, 1, 3, 4], :] *= -1.0
    return J


def manipulability(q: Sequence[float]) -> float:
    """Yoshikawa manipulability sqrt(det(J J^T)) = |det J| of the 6x6 Jacobian at q [rad]
    (mixed units; 0 at a singularity). Closed form for the UR5 via singularity_measures."""
    sh, wr, el = singularity_measures(q)
    return abs(A2 * A3) * sh * wr * el


__all__ = [
    'JOINT_NAMES',
    'IKResult',
    'STATUSES',
    'forward',
    'forward_base',
    'inverse_all',
    'inverse_branches',
    'inverse_nearest',
    'base_to_base_link',
    'base_link_to_base',
    'jacobian',
    'twist',
    'manipulability',
    'singularity_measures',
    'T_BASE_LINK_BASE',
]
