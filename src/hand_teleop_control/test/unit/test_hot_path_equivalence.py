"""The scalar hot paths of so3, the rotation One-Euro filter and ur5_kinematics.jacobian agree
with the versions they replaced (session 1's code, kept below; the Jacobian's generic DH chain
stays in the module) over randomized input: so3 exactly, the filter and Jacobian to round-off
(numpy's 3x3 products sum in another order)."""

import math

import numpy as np

from hand_teleop_control.filters import OneEuroParams, OneEuroRotation, smoothing_factor
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as K


# ---- the numpy versions as they were (session 1) ------------------------------------------------
def ref_exp(rv):
    x, y, z = float(rv[0]), float(rv[1]), float(rv[2])
    th2 = x * x + y * y + z * z
    if th2 < 1e-18:
        a, b = 1.0, 0.5
    else:
        th = math.sqrt(th2)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    return np.array(
        [
            [1.0 + b * (x * x - th2), b * x * y - a * z, b * x * z + a * y],
            [b * x * y + a * z, 1.0 + b * (y * y - th2), b * y * z - a * x],
            [b * x * z - a * y, b * y * z + a * x, 1.0 + b * (z * z - th2)],
        ]
    )


def ref_log(R):
    R = np.asarray(R, dtype=float)
    c = max(-1.0, min(1.0, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)))
    th = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-6:
        return 0.5 * v
    if math.pi - th > 1e-4:
        return (th / (2.0 * math.sin(th))) * v
    B = 0.5 * (R + np.eye(3))
    k = int(np.argmax(np.diag(B)))
    axis = B[:, k] / math.sqrt(max(B[k, k], 1e-12))
    if np.dot(axis, v) < 0.0:
        axis = -axis
    return th * axis / np.linalg.norm(axis)


def ref_renormalize(R):
    (a0, b0, _), (a1, b1, _), (a2, b2, _) = np.asarray(R, dtype=float).tolist()
    k = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    a0, a1, a2 = a0 * k, a1 * k, a2 * k
    d = a0 * b0 + a1 * b1 + a2 * b2
    b0, b1, b2 = b0 - d * a0, b1 - d * a1, b2 - d * a2
    k = 1.0 / math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
    b0, b1, b2 = b0 * k, b1 * k, b2 * k
    return np.array([[a0, b0, a1 * b2 - a2 * b1], [a1, b1, a2 * b0 - a0 * b2], [a2, b2, a0 * b1 - a1 * b0]])


class RefOneEuroRotation:
    def __init__(self, params):
        self.p, self._R, self._w, self._t = params, None, 0.0, None

    def __call__(self, R, t):
        R = np.asarray(R, dtype=float)
        if not self.p.enabled:
            return R.copy()
        if self._R is None or t - self._t > self.p.reset_after:
            self._R, self._w, self._t = R.copy(), 0.0, t
            return R.copy()
        dt = t - self._t
        if dt <= 0.0:
            return self._R.copy()
        rv = ref_log(self._R.T @ R)
        a_d = smoothing_factor(self.p.d_cutoff, dt)
        self._w += a_d * (float(np.linalg.norm(rv)) / dt - self._w)
        a = smoothing_factor(self.p.min_cutoff + self.p.beta * self._w, dt)
        self._R = ref_renormalize(self._R @ ref_exp(a * rv))
        self._t = t
        return self._R.copy()


def random_rotation(rng, max_angle=math.pi):
    axis = rng.normal(size=3)
    return so3.exp(axis / np.linalg.norm(axis) * rng.uniform(0.0, max_angle))


# ---- tests ------------------------------------------------------------------------------------
def test_exp_log_renormalize_match_numpy():
    rng = np.random.default_rng(11)
    for _ in range(5000):
        rv = rng.normal(size=3) * 10.0 ** rng.uniform(-10, 0.5)
        for v in (rv, rv.tolist()):
            np.testing.assert_array_equal(so3.exp(v), ref_exp(v))
        R = random_rotation(rng)
        np.testing.assert_array_equal(so3.log(R), ref_log(R))
        Rd = R + rng.normal(scale=1e-9, size=(3, 3))
        np.testing.assert_array_equal(so3.renormalize(Rd), ref_renormalize(Rd))
    for th in (math.pi, math.pi - 5e-5, 1e-7, 0.0):  # near-pi and near-zero branches
        R = so3.exp([0.0, th, 0.0])
        np.testing.assert_array_equal(so3.log(R), ref_log(R))
        np.testing.assert_array_equal(so3.log(R.tolist()), ref_log(R))
    assert so3.exp([0.1, 0.2, 0.3]).shape == (3, 3) and so3.log(np.eye(3)).shape == (3,)


def test_rotation_filter_matches_numpy_version():
    rng = np.random.default_rng(12)
    for case in range(40):
        p = OneEuroParams(
            min_cutoff=rng.uniform(0.5, 5.0),
            beta=rng.uniform(0.0, 10.0),
            d_cutoff=rng.uniform(0.5, 3.0),
            reset_after=0.5,
        )
        new, ref = OneEuroRotation(p), RefOneEuroRotation(p)
        R, t = random_rotation(rng), 0.0
        for k in range(300):
            R = R @ so3.exp(rng.normal(scale=rng.choice([0.001, 0.05, 0.5]), size=3))
            t += float(rng.choice([0.009, 0.0, -0.002, 0.02, 0.7]))  # repeats, reorders, gaps
            a, b = new(R, t), ref(R, t)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_jacobian_matches_the_generic_chain():
    rng = np.random.default_rng(13)
    for _ in range(5000):
        q = rng.uniform(-2 * math.pi, 2 * math.pi, 6)
        np.testing.assert_allclose(K.jacobian(q), K._jacobian_chain(q), rtol=0, atol=1e-14)


def test_twist_is_jacobian_times_joint_speed():
    rng = np.random.default_rng(14)
    for _ in range(2000):
        q, qd = rng.uniform(-2 * math.pi, 2 * math.pi, 6), rng.normal(size=6)
        np.testing.assert_allclose(K.twist(q, qd), K.jacobian(q) @ qd, rtol=0, atol=1e-14)
        np.testing.assert_allclose(K.twist(q.tolist(), qd.tolist()), K.jacobian(q) @ qd, rtol=0, atol=1e-14)


def ref_inverse_nearest(T, q_ref, joint_limits=None):
    """Session 1's inverse_nearest: all branches solved, then the nearest selected."""
    r = K._target_base_rows(T)
    ref = [float(v) for v in q_ref]
    if r is None or not all(math.isfinite(v) for v in ref):
        return K.IKResult(None, K.UNREACHABLE, -1)
    lo, hi = K._DEFAULT_LIMITS if joint_limits is None else K._limits6_convert(*joint_limits)
    h, sols = K._solve(r, ref[5])
    best, best_cost = None, math.inf
    for s in sols:
        cost, qs = 0.0, [0.0] * 6
        for j in range(6):
            d = math.remainder(s[j + 1] - ref[j], 2 * math.pi)
            w = ref[j] + d
            if w > hi[j]:
                w -= 2 * math.pi
                if w < lo[j]:
                    break
                d -= 2 * math.pi
            elif w < lo[j]:
                w += 2 * math.pi
                if w > hi[j]:
                    break
                d += 2 * math.pi
            qs[j] = w
            cost += d * d
            if cost >= best_cost:
                break
        else:
            best_cost, best = cost, (s, qs)
    if best is None:
        return K.IKResult(None, K.UNREACHABLE, -1)
    s, qs = best
    if h < K.SHOULDER_TOL:
        return K.IKResult(None, K.SINGULAR_SHOULDER, s[0])
    if s[7] < K.WRIST_TOL:
        return K.IKResult(None, K.SINGULAR_WRIST, s[0])
    if s[8] < K.ELBOW_TOL:
        return K.IKResult(None, K.SINGULAR_ELBOW, s[0])
    return K.IKResult(np.array(qs), K.OK, s[0])


def _same_ik(a, b):
    return (
        a.status == b.status
        and a.branch == b.branch
        and ((a.q is None and b.q is None) or (a.q is not None and b.q is not None and np.array_equal(a.q, b.q)))
    )


def test_pruned_inverse_nearest_equals_selecting_from_all_branches():
    rng = np.random.default_rng(15)
    limits = [
        None,
        ((-math.pi,) * 6, (math.pi,) * 6),
        (
            (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi),
            (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi),
        ),
        ((-1.0, -3.0, -2.5, -4.0, -1.0, -6.0), (1.0, 0.0, 2.5, 4.0, 3.0, 6.0)),
    ]
    for k in range(6000):
        q = rng.uniform(-2 * math.pi, 2 * math.pi, 6)
        kind = k % 5
        if kind == 1:
            q[4] = rng.choice([0.0, math.pi]) + rng.normal(scale=1e-4)  # wrist near singular
        elif kind == 2:
            q[2] = rng.choice([0.0, math.pi]) + rng.normal(scale=1e-4)  # elbow near singular
        elif kind == 3:  # exactly singular: tied branches
            q[4 if k % 2 else 2] = 0.0
        T = K.forward(q)
        if k % 7 == 0:
            T[:3, 3] *= rng.uniform(0.9, 1.6)  # some out of reach
        near = q + rng.normal(scale=rng.choice([1e-3, 0.1, 1.0]), size=6)
        far = rng.uniform(-2 * math.pi, 2 * math.pi, 6)
        for q_ref in (near, far, q):
            lim = limits[k % len(limits)]
            got = K.inverse_nearest(T, q_ref) if lim is None else K.inverse_nearest(T, q_ref, lim)
            assert _same_ik(got, ref_inverse_nearest(T, q_ref, lim)), (q, q_ref, lim)
