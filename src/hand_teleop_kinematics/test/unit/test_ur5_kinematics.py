"""Tests of the UR5 kinematics against reference/ur_controller.md §4-5.

FK is checked against numbers typed in from the reference (zero pose, home pose) and against two
independent models written here: the generic standard-DH product and the kinetic URDF joint chain
(§4.2, base_link -> tool0 with origin xyz/rpy). IK is checked by FK round trips, by brute force
over every branch and every +-2 pi shift for the nearest solution, and at each singularity.
"""

import itertools
import math

import numpy as np
import pytest

from hand_teleop_kinematics import ur5_kinematics as K

PI = math.pi
Q0 = [-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324]  # paper's start configuration
RNG_SEED = 20190703

# ---- independent models -----------------------------------------------------------------------
# §4.1 table, typed in.
DH = [
    (0.0, 0.089159, PI / 2),
    (-0.42500, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, 0.10915, PI / 2),
    (0.0, 0.09465, -PI / 2),
    (0.0, 0.0823, 0.0),
]


def dh_base_tool0(q):
    """Controller base -> flange by the textbook standard-DH product."""
    T = np.eye(4)
    for (a, d, alpha), th in zip(DH, q):
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(alpha), math.sin(alpha)
        T = T @ np.array(
            [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
        )
    return T


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _origin(xyz, rpy):
    T = np.eye(4)
    T[:3, :3] = _rpy(*rpy)
    T[:3, 3] = xyz
    return T


def _axis_rot(axis, th):
    T = np.eye(4)
    c, s = math.cos(th), math.sin(th)
    if axis == 'z':
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    else:  # y
        T[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return T


# §4.2 URD-k chain, typed in: (origin xyz, origin rpy, axis).
URDF_CHAIN = [
    ((0, 0, 0.089159), (0, 0, 0), 'z'),
    ((0, 0.13585, 0), (0, PI / 2, 0), 'y'),
    ((0, -0.1197, 0.425), (0, 0, 0), 'y'),
    ((0, 0, 0.39225), (0, PI / 2, 0), 'y'),
    ((0, 0.093, 0), (0, 0, 0), 'z'),
    ((0, 0, 0.09465), (0, 0, 0), 'y'),
]
URDF_TOOL0 = ((0, 0.0823, 0), (-PI / 2, 0, 0))
URDF_BASE = ((0, 0, 0), (0, 0, -PI))  # base_link -> base


def urdf_base_link_tool0(q):
    T = np.eye(4)
    for (xyz, rpy, axis), th in zip(URDF_CHAIN, q):
        T = T @ _origin(xyz, rpy) @ _axis_rot(axis, th)
    return T @ _origin(*URDF_TOOL0)


def random_q(rng, n):
    return rng.uniform(-PI, PI, size=(n, 6))


def wrap(a):
    return (np.asarray(a) + PI) % (2 * PI) - PI


def ang_dist(a, b):
    return np.abs(wrap(np.asarray(a) - np.asarray(b)))


def pose_err(A, B):
    return float(np.max(np.abs(A - B)))


def q4_for_shoulder_singularity(q2, q3):
    """q4 putting the wrist point on the shoulder singular plane: a2 c2 + a3 c23 + d5 s234 = 0."""
    x = K.A2 * math.cos(q2) + K.A3 * math.cos(q2 + q3)
    return math.asin(-x / K.D5) - q2 - q3


# ---- forward kinematics ------------------------------------------------------------------------
def test_joint_names():
    assert K.JOINT_NAMES == (
        'shoulder_pan_joint',
        'shoulder_lift_joint',
        'elbow_joint',
        'wrist_1_joint',
        'wrist_2_joint',
        'wrist_3_joint',
    )


def test_zero_pose_matches_reference_numbers():
    # §4.1: base -> tool0 at q = 0 is (-0.81725, -0.19145, -0.005491), rotation vector (pi/2, 0, 0).
    Tb = K.forward_base([0] * 6)
    np.testing.assert_allclose(Tb[:3, 3], [-0.81725, -0.19145, -0.005491], atol=1e-12)
    np.testing.assert_allclose(Tb[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)
    # §4.5: base_link -> tool0 at q = 0 is (+0.81725, +0.19145, -0.005491).
    T = K.forward([0] * 6)
    np.testing.assert_allclose(T[:3, 3], [0.81725, 0.19145, -0.005491], atol=1e-12)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])


def test_home_pose_matches_reference_numbers():
    # §4.1: q = [0, -pi/2, 0, -pi/2, 0, 0] -> flange at (0, -0.19145, 1.001059) in base.
    q = [0, -PI / 2, 0, -PI / 2, 0, 0]
    np.testing.assert_allclose(K.forward_base(q)[:3, 3], [0, -0.19145, 1.001059], atol=1e-12)
    np.testing.assert_allclose(K.forward(q)[:3, 3], [0, 0.19145, 1.001059], atol=1e-12)


@pytest.mark.parametrize('q', [[0] * 6, Q0, [0, -PI / 2, 0, -PI / 2, 0, 0], [1, -2, 3, -1, 0.5, 2]])
def test_known_poses_match_dh_and_urdf_models(q):
    T = K.forward(q)
    np.testing.assert_allclose(K.forward_base(q), dh_base_tool0(q), atol=1e-14)
    np.testing.assert_allclose(T, urdf_base_link_tool0(q), atol=1e-12)
    # base = base_link * Rz(pi) (URDF base_link-base_fixed_joint)
    np.testing.assert_allclose(K.forward_base(q), np.linalg.inv(_origin(*URDF_BASE)) @ T, atol=1e-12)


def test_q0_pose_is_in_front_of_the_robot_near_table_height():
    # Paper's start pose: gripper ahead of the robot (+x in base_link), flange z roughly along +x.
    T = K.forward(Q0)
    assert 0.3 < T[0, 3] < 0.5 and abs(T[1, 3]) < 0.15 and 0.0 < T[2, 3] < 0.2
    assert T[0, 2] > 0.95
    np.testing.assert_allclose(T, urdf_base_link_tool0(Q0), atol=1e-12)


def test_random_fk_matches_both_models():
    rng = np.random.default_rng(RNG_SEED)
    for q in random_q(rng, 300):
        T = K.forward(q)
        assert pose_err(T, urdf_base_link_tool0(q)) < 1e-12
        assert pose_err(K.forward_base(q), dh_base_tool0(q)) < 1e-14
        np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-13)


def test_forward_rejects_bad_input():
    with pytest.raises(ValueError):
        K.forward([0] * 5)
    with pytest.raises(ValueError):
        K.forward([0, 0, float('nan'), 0, 0, 0])
    with pytest.raises(ValueError):
        K.forward([0, 0, 0, float('inf'), 0, 0])


def test_frame_conversions():
    rng = np.random.default_rng(1)
    for q in random_q(rng, 20):
        Tb, Tl = K.forward_base(q), K.forward(q)
        np.testing.assert_allclose(K.base_to_base_link(Tb), Tl, atol=1e-15)
        np.testing.assert_allclose(K.base_link_to_base(Tl), Tb, atol=1e-15)
        np.testing.assert_allclose(K.base_link_to_base(K.base_to_base_link(Tb)), Tb, atol=0)
    np.testing.assert_allclose(K.T_BASE_LINK_BASE, _origin(*URDF_BASE), atol=1e-15)
    # inputs are not modified
    T = np.eye(4)
    K.base_to_base_link(T)
    np.testing.assert_array_equal(T, np.eye(4))
    with pytest.raises(ValueError):
        K.base_to_base_link(np.eye(3))


# ---- inverse: round trips and branches ----------------------------------------------------------
def test_round_trip_thousands_of_random_poses():
    rng = np.random.default_rng(RNG_SEED)
    qs = random_q(rng, 3000)
    counts = np.zeros(9, dtype=int)
    seen_branches = set()
    worst_pose = worst_q = 0.0
    for q in qs:
        T = K.forward(q)
        br, sols = K.inverse_branches(T, q6_des=q[5])
        assert sols.shape[1] == 6 and len(br) == len(sols) and len(sols) <= 8
        counts[len(sols)] += 1
        seen_branches.update(br.tolist())
        assert np.all(sols > -PI) and np.all(sols <= PI)
        for s in sols:
            worst_pose = max(worst_pose, pose_err(K.forward(s), T))
        # the generating joints are one of the solutions
        worst_q = max(worst_q, float(np.min(np.max(ang_dist(sols, q), axis=1))))
        np.testing.assert_array_equal(K.inverse_all(T, q6_des=q[5]), sols)
    assert worst_pose <= 1e-9, worst_pose
    assert worst_q <= 1e-9, worst_q
    assert seen_branches == set(range(8))
    assert counts[8] > 0.4 * len(qs)  # a generic pose has all 8 branches


def test_every_branch_round_trips_and_is_selectable():
    rng = np.random.default_rng(7)
    checked = 0
    for q in random_q(rng, 400):
        T = K.forward(q)
        br, sols = K.inverse_branches(T, q6_des=q[5])
        if len(sols) != 8:
            continue
        assert sorted(br.tolist()) == list(range(8))
        for b, s in zip(br, sols):
            assert pose_err(K.forward(s), T) <= 1e-9
            sh, wr, el = K.singularity_measures(s)
            if min(sh, wr, el) < 0.02:
                continue
            res = K.inverse_nearest(T, s)
            assert res.status == 'ok' and res.branch == b
            assert np.max(np.abs(res.q - s)) <= 1e-9
        # branch bits: elbow bit flips the sign of q3, wrist bit the sign of q5
        by = dict(zip(br.tolist(), sols))
        for b in range(0, 8, 2):
            assert by[b][2] == pytest.approx(-by[b + 1][2], abs=1e-9)
        for b in (0, 1, 4, 5):
            assert by[b][4] == pytest.approx(-by[b + 2][4], abs=1e-9)
        checked += 1
    assert checked > 100


def _brute_nearest(sols, q_ref, lo, hi):
    """Nearest solution over every branch and every combination of 2 pi shifts in [lo, hi]."""
    best, best_cost = None, math.inf
    shifts = np.array(list(itertools.product((-2, -1, 0, 1, 2), repeat=6))) * 2 * PI
    for s in sols:
        cand = s[None, :] + shifts
        ok = np.all((cand >= lo) & (cand <= hi), axis=1)
        if not ok.any():
            continue
        cand = cand[ok]
        cost = np.sum((cand - q_ref) ** 2, axis=1)
        i = int(np.argmin(cost))
        if cost[i] < best_cost:
            best, best_cost = cand[i], cost[i]
    return best, best_cost


@pytest.mark.parametrize(
    'limits',
    [
        (-2 * PI, 2 * PI),
        (-PI, PI),
        ((-2 * PI, -2 * PI, -PI, -2 * PI, -2 * PI, -2 * PI), (2 * PI, 2 * PI, PI, 2 * PI, 2 * PI, 2 * PI)),
    ],
)
def test_nearest_matches_brute_force_with_wrapping(limits):
    rng = np.random.default_rng(11)
    lo = np.broadcast_to(np.asarray(limits[0], float), (6,))
    hi = np.broadcast_to(np.asarray(limits[1], float), (6,))
    compared = 0
    for _ in range(150):
        q = rng.uniform(-PI, PI, 6)
        T = K.forward(q)
        q_ref = rng.uniform(lo, hi)  # anywhere in the limits, often several turns away
        res = K.inverse_nearest(T, q_ref, joint_limits=limits, shoulder_tol=0, wrist_tol=0, elbow_tol=0)
        sols = K.inverse_all(T, q6_des=q_ref[5])
        best, cost = _brute_nearest(sols, q_ref, lo, hi)
        if best is None:
            assert res.status == 'unreachable' and res.q is None
            continue
        assert res.status == 'ok'
        assert np.all(res.q >= lo) and np.all(res.q <= hi)
        assert pose_err(K.forward(res.q), T) <= 1e-9
        assert np.sum((res.q - q_ref) ** 2) == pytest.approx(cost, abs=1e-9)
        compared += 1
    assert compared > 100


def test_wrapping_follows_the_reference_across_turns():
    # q_ref a full turn away on some joints: the answer stays next to q_ref, not in (-pi, pi].
    q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 2.9])
    T = K.forward(q)
    shift = np.array([-2 * PI, 0, 0, 2 * PI, 0, -2 * PI])  # all still inside +-2 pi
    res = K.inverse_nearest(T, q + shift + 0.01)
    assert res.status == 'ok'
    np.testing.assert_allclose(res.q, q + shift, atol=1e-9)
    # a shift that would leave the +-2 pi limits is not taken: 0.3 + 2 pi > 2 pi
    res = K.inverse_nearest(T, q + np.array([2 * PI - 0.1, 0, 0, 0, 0, 0]))
    assert res.status == 'ok' and np.all(np.abs(res.q) <= 2 * PI)
    assert pose_err(K.forward(res.q), T) <= 1e-9
    res = K.inverse_nearest(T, q + np.array([2 * PI - 0.1, 0, 0, 0, 0, 0]), joint_limits=(-2 * PI, 2 * PI + 0.5))
    assert res.status == 'ok' and res.q[0] == pytest.approx(0.3 + 2 * PI, abs=1e-9)
    # wrist 3 just past +pi with a reference just below -pi: wrapping picks the short way round
    q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, PI - 0.01])
    res = K.inverse_nearest(K.forward(q), q + np.array([0, 0, 0, 0, 0, -2 * PI + 0.03]))
    assert res.status == 'ok'
    assert res.q[5] == pytest.approx(q[5] - 2 * PI, abs=1e-9)
    # with +-pi limits the same target must come back inside the limits
    res = K.inverse_nearest(K.forward(q), np.array([0.3, -1.2, 1.4, -0.7, 1.1, -PI]), joint_limits=(-PI, PI))
    assert res.status == 'ok' and -PI <= res.q[5] <= PI


def test_joint_limits_that_exclude_every_branch_are_unreachable():
    q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 2.9])
    T = K.forward(q)
    lo = [-0.1, -PI, -PI, -PI, -PI, -PI]  # no branch has q1 near 0.3 +- 2 pi in [-0.1, 0.1]
    hi = [0.1, PI, PI, PI, PI, PI]
    sols = K.inverse_all(T)
    assert not np.any(np.abs(sols[:, 0]) <= 0.1)
    res = K.inverse_nearest(T, q, joint_limits=(lo, hi))
    assert res == K.IKResult(None, 'unreachable', -1)


def test_small_target_steps_stay_on_the_branch():
    # teleop-like path: successive targets 1 mm / 0.01 rad apart keep the joints continuous
    rng = np.random.default_rng(3)
    q = np.array(Q0)
    for _ in range(300):
        T = K.forward(q)
        T[:3, 3] += rng.normal(0, 0.001, 3)
        res = K.inverse_nearest(T, q)
        if res.status != 'ok':
            continue
        assert np.max(np.abs(res.q - q)) < 0.1
        assert pose_err(K.forward(res.q), T) <= 1e-9
        q = res.q


# ---- singular and unreachable targets -----------------------------------------------------------
def test_shoulder_singularity():
    for q2, q3 in ((-PI / 2, 0.1), (-1.2, -0.77), (-2.0, 0.75)):
        q4 = q4_for_shoulder_singularity(q2, q3)
        q = [0.4, q2, q3, q4, 1.0, 0.2]
        assert K.singularity_measures(q)[0] < 1e-12
        assert K.manipulability(q) < 1e-12
        T = K.forward(q)
        res = K.inverse_nearest(T, q)
        assert res.status == 'singular_shoulder' and res.q is None and 0 <= res.branch < 8
        # the analytic solutions still exist (the two q1 branches merge) and round-trip
        sols = K.inverse_all(T, q6_des=q[5])
        assert len(sols) > 0
        assert max(pose_err(K.forward(s), T) for s in sols) <= 1e-9
        # 5 mm away from the singular plane (along the arm plane's horizontal) it is solvable
        Tb = K.forward_base(q)
        c1, s1 = math.cos(q[0]), math.sin(q[0])
        Tb[:3, 3] += 0.005 * np.array([c1, s1, 0.0])
        res = K.inverse_nearest(K.base_to_base_link(Tb), q)
        assert res.status == 'ok'


def test_inside_shoulder_cylinder_is_unreachable():
    # wrist point on the base axis: closer than d4 to it, no q1 exists
    T = K.forward(Q0)
    T[:3, 3] = [0.0, 0.0, 0.4] + K.D6 * T[:3, 2]
    assert K.inverse_all(T).shape == (0, 6)
    assert K.inverse_nearest(T, Q0) == K.IKResult(None, 'unreachable', -1)


@pytest.mark.parametrize('q5', [0.0, PI, -PI, 2e-4])
def test_wrist_singularity(q5):
    q = [0.3, -1.0, 1.2, -0.5, q5, 0.7]
    T = K.forward(q)
    res = K.inverse_nearest(T, q)
    assert res.status == 'singular_wrist' and res.q is None and 0 <= res.branch < 8
    sols = K.inverse_all(T, q6_des=0.7)
    assert len(sols) >= 4
    assert max(pose_err(K.forward(s), T) for s in sols) <= 1e-9
    if q5 in (0.0, PI, -PI):
        # q6 is free: it is set to q6_des on the singular branches, and the pose still matches
        sing = sols[np.abs(np.sin(sols[:, 4])) < 1e-9]
        assert len(sing) > 0
        np.testing.assert_allclose(sing[:, 5], 0.7, atol=1e-12)
        sols2 = K.inverse_all(T, q6_des=-2.0)
        sing2 = sols2[np.abs(np.sin(sols2[:, 4])) < 1e-9]
        np.testing.assert_allclose(sing2[:, 5], -2.0, atol=1e-12)
        assert max(pose_err(K.forward(s), T) for s in sols2) <= 1e-9
    # with the band switched off the nearest solution is the generating one
    res = K.inverse_nearest(T, q, wrist_tol=0.0)
    assert res.status == 'ok' and pose_err(K.forward(res.q), T) <= 1e-9


@pytest.mark.parametrize('q3', [0.0, 1e-4, -1e-4])
def test_elbow_singularity_stretched(q3):
    q = [0.2, -0.9, q3, -1.0, 1.3, 0.4]
    T = K.forward(q)
    res = K.inverse_nearest(T, q)
    assert res.status == 'singular_elbow' and res.q is None
    sols = K.inverse_all(T, q6_des=q[5])
    assert len(sols) >= 2
    assert max(pose_err(K.forward(s), T) for s in sols) <= 1e-9
    res = K.inverse_nearest(T, q, elbow_tol=0.0)
    assert res.status == 'ok' and pose_err(K.forward(res.q), T) <= 1e-9


def test_beyond_stretched_reach_is_unreachable():
    q = [0.2, -0.9, 0.0, -1.0, 1.3, 0.4]
    Tb = K.forward_base(q)
    # push the target 1 mm further along the stretched upper arm + forearm direction
    q2 = q[1]
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    arm_dir = np.array([c1 * math.cos(q2), s1 * math.cos(q2), math.sin(q2)]) * np.sign(K.A2)
    Tb[:3, 3] += 0.001 * arm_dir
    T = K.base_to_base_link(Tb)
    assert K.inverse_all(T).shape == (0, 6)
    assert K.inverse_nearest(T, q).status == 'unreachable'


def test_far_and_malformed_targets_are_unreachable():
    T = K.forward(Q0)
    far = T.copy()
    far[:3, 3] = [2.0, 0.0, 0.3]
    assert K.inverse_nearest(far, Q0) == K.IKResult(None, 'unreachable', -1)
    assert K.inverse_all(far).shape == (0, 6)
    for bad in (float('nan'), float('inf')):
        Tn = T.copy()
        Tn[1, 3] = bad
        assert K.inverse_nearest(Tn, Q0).status == 'unreachable'
        assert K.inverse_all(Tn).shape == (0, 6)
        q_bad = list(Q0)
        q_bad[2] = bad
        assert K.inverse_nearest(T, q_bad).status == 'unreachable'
    skew = T.copy()
    skew[:3, :3] *= 1.01  # not a rotation
    assert K.inverse_nearest(skew, Q0).status == 'unreachable'
    mirrored = T.copy()
    mirrored[:3, 1] *= -1  # left-handed
    assert K.inverse_nearest(mirrored, Q0).status == 'unreachable'
    with pytest.raises(ValueError):
        K.inverse_nearest(np.eye(3), Q0)
    with pytest.raises(ValueError):
        K.inverse_nearest(T, Q0[:5])


def test_result_type():
    res = K.inverse_nearest(K.forward(Q0), Q0)
    assert isinstance(res, K.IKResult) and res.status in K.STATUSES
    assert res.status == 'ok' and isinstance(res.q, np.ndarray) and res.q.shape == (6,)
    np.testing.assert_allclose(res.q, Q0, atol=1e-9)
    # plain nested lists work as input too
    res2 = K.inverse_nearest(K.forward(Q0).tolist(), list(Q0))
    np.testing.assert_allclose(res2.q, res.q, atol=0)


# ---- Jacobian and manipulability -----------------------------------------------------------------
def _numeric_jacobian(q, h=1e-6):
    q = np.asarray(q, float)
    T = K.forward(q)
    J = np.zeros((6, 6))
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = h
        Tp, Tm = K.forward(q + dq), K.forward(q - dq)
        J[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T
        J[3:, j] = [W[2, 1], W[0, 2], W[1, 0]]
    return J


def test_jacobian_matches_finite_differences_in_base_link():
    rng = np.random.default_rng(5)
    for q in list(random_q(rng, 50)) + [Q0]:
        np.testing.assert_allclose(K.jacobian(q), _numeric_jacobian(q), atol=1e-8)


def test_manipulability_is_abs_det_and_zero_at_singularities():
    rng = np.random.default_rng(6)
    for q in random_q(rng, 200):
        J = K.jacobian(q)
        assert K.manipulability(q) == pytest.approx(math.sqrt(abs(np.linalg.det(J @ J.T))), rel=1e-7, abs=1e-14)
    assert K.manipulability(Q0) > 0.01
    assert K.manipulability([0.3, -1.0, 1.2, -0.5, 0.0, 0.7]) < 1e-15  # wrist
    assert K.manipulability([0.2, -0.9, 0.0, -1.0, 1.3, 0.4]) < 1e-15  # elbow
    q4 = q4_for_shoulder_singularity(-1.2, -0.77)
    assert K.manipulability([0.4, -1.2, -0.77, q4, 1.0, 0.2]) < 1e-12  # shoulder
    with pytest.raises(ValueError):
        K.jacobian([0.0] * 5)


def test_inverse_all_wraps_to_half_open_interval():
    # -pi and pi are the same angle: inverse_all reports +pi, never -pi
    for q in ([0.3, -1.0, 1.2, -0.5, 1.0, -PI], [0.3, -1.0, 1.2, -0.5, 1.0, PI], [-PI, -1.0, 1.2, -0.5, 1.0, 0.2]):
        sols = K.inverse_all(K.forward(q), q6_des=q[5])
        assert np.all(sols > -PI) and np.all(sols <= PI)
        assert np.min(np.max(ang_dist(sols, q), axis=1)) < 1e-9
    sols = K.inverse_all(K.forward([0.3, -1.0, 1.2, -0.5, 1.0, -PI]))
    near = sols[np.argmin(np.max(ang_dist(sols, [0.3, -1.0, 1.2, -0.5, 1.0, PI]), axis=1))]
    assert near[5] == pytest.approx(PI, abs=1e-9)


@pytest.mark.parametrize('q5_offset', [1e-13, 1e-11, 1e-9, 1e-7, 1e-5])
@pytest.mark.parametrize('q5_base', [0.0, PI])
def test_round_trip_near_the_wrist_singularity(q5_offset, q5_base):
    # acos-based q5 would lose ~8 digits here; every returned solution must still reproduce T
    rng = np.random.default_rng(17)
    for _ in range(100):
        q = rng.uniform(-PI, PI, 6)
        q[4] = q5_base + q5_offset * rng.choice([-1.0, 1.0])
        T = K.forward(q)
        sols = K.inverse_all(T, q6_des=q[5])
        assert len(sols) > 0
        assert max(pose_err(K.forward(s), T) for s in sols) <= 1e-9


@pytest.mark.parametrize('q3', [1e-12, 1e-9, 1e-6, PI - 1e-9])
def test_round_trip_near_the_elbow_singularity(q3):
    rng = np.random.default_rng(19)
    for _ in range(100):
        q = rng.uniform(-PI, PI, 6)
        q[2] = q3
        T = K.forward(q)
        sols = K.inverse_all(T, q6_des=q[5])
        if len(sols) == 0:
            continue  # folded poses can put the wrist inside the shoulder cylinder
        assert max(pose_err(K.forward(s), T) for s in sols) <= 1e-9
