"""Tests of the control-path safety limits (hand_teleop_control.safety), including NaN/Inf input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hand_teleop_control import safety as S

NAN, INF = float('nan'), float('inf')
finite = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)
vec6 = st.lists(finite, min_size=6, max_size=6)
BAD_VECTORS = [[NAN, 0, 0, 0, 0, 0], [0, 0, INF, 0, 0, 0], [0, 0, 0, 0, 0, -INF], None, 'abc', [], [[1, 2], [3]]]


# ---- is_finite_vector ---------------------------------------------------------------------------
def test_is_finite_vector():
    assert S.is_finite_vector([1, 2, 3])
    assert S.is_finite_vector(np.zeros(6), 6)
    assert not S.is_finite_vector(np.zeros(5), 6)
    for bad in BAD_VECTORS:
        assert not S.is_finite_vector(bad)


# ---- scale_joint_velocity ---------------------------------------------------------------------
def test_scale_keeps_direction_and_limits_each_joint():
    qd = np.array([1.0, -6.0, 2.0, 0.0, 0.5, 3.0])
    out, scale = S.scale_joint_velocity(qd, 3.0)
    assert scale == pytest.approx(0.5)
    np.testing.assert_allclose(out, qd * 0.5)
    lim = np.array([0.5, 10, 10, 10, 10, 10])
    out, scale = S.scale_joint_velocity(qd, lim)
    assert scale == pytest.approx(0.5)  # joint 0 (1.0 > 0.5) is the tightest
    np.testing.assert_array_less(np.abs(out), lim + 1e-12)


def test_scale_leaves_slow_commands_alone():
    qd = [0.1, -0.2, 0.3, 0, 0, 0]
    out, scale = S.scale_joint_velocity(qd, S.Limits().qd_max)
    assert scale == 1.0
    np.testing.assert_array_equal(out, qd)


@pytest.mark.parametrize('bad', BAD_VECTORS)
def test_scale_rejects_bad_input(bad):
    out, scale = S.scale_joint_velocity(bad, 3.0)
    assert scale == 0.0 and np.all(out == 0) and np.all(np.isfinite(out))


@pytest.mark.parametrize('lim', [0.0, -1.0, NAN, INF, [3.0] * 5])
def test_scale_rejects_bad_limits(lim):
    out, scale = S.scale_joint_velocity([1.0] * 6, lim)
    assert scale == 0.0 and np.all(out == 0)


@settings(max_examples=200, deadline=None)
@given(vec6, st.floats(min_value=0.01, max_value=10))
def test_scale_property(qd, lim):
    out, scale = S.scale_joint_velocity(qd, lim)
    assert 0.0 < scale <= 1.0 or (scale == 1.0)
    assert np.all(np.abs(out) <= lim * (1 + 1e-12))
    np.testing.assert_allclose(out, np.asarray(qd) * scale, atol=1e-12)


# ---- limit_acceleration -------------------------------------------------------------------------
def test_acceleration_limit_caps_the_change_and_keeps_the_segment():
    prev = np.zeros(6)
    cmd = np.array([1.0, 0.5, 0, 0, 0, -2.0])
    out = S.limit_acceleration(cmd, prev, a_max=3.0, dt=0.008)
    step = out - prev
    assert np.max(np.abs(step)) == pytest.approx(3.0 * 0.008)
    np.testing.assert_allclose(step / np.linalg.norm(step), cmd / np.linalg.norm(cmd))
    # small changes pass unchanged
    out = S.limit_acceleration(prev + 0.001, prev, 3.0, 0.008)
    np.testing.assert_array_equal(out, prev + 0.001)


def test_acceleration_limit_reaches_target_in_the_expected_number_of_steps():
    qd = np.zeros(6)
    target = np.full(6, 1.0)
    steps = 0
    while not np.allclose(qd, target) and steps < 1000:
        qd = S.limit_acceleration(target, qd, 2.0, 0.01)
        steps += 1
    assert steps == 50  # 1 rad/s at 2 rad/s^2 takes 0.5 s


@pytest.mark.parametrize(
    'args',
    [
        ([NAN] * 6, [0] * 6, 1.0, 0.008),
        ([0] * 6, [INF] * 6, 1.0, 0.008),
        ([1] * 6, [0] * 6, NAN, 0.008),
        ([1] * 6, [0] * 6, 1.0, 0.0),
        ([1] * 6, [0] * 6, 1.0, NAN),
        ([1] * 6, [0] * 5, 1.0, 0.008),
        ([1] * 6, [0] * 6, -1.0, 0.008),
    ],
)
def test_acceleration_limit_rejects_bad_input(args):
    out = S.limit_acceleration(*args)
    assert out.shape == (6,) and np.all(out == 0)


@settings(max_examples=200, deadline=None)
@given(vec6, vec6, st.floats(min_value=0.1, max_value=20), st.floats(min_value=1e-3, max_value=0.1))
def test_acceleration_property(cmd, prev, a, dt):
    out = S.limit_acceleration(cmd, prev, a, dt)
    assert np.all(np.abs(out - np.asarray(prev)) <= a * dt * (1 + 1e-9) + 1e-12)


# ---- joint_position_margin ---------------------------------------------------------------------
def test_margin_never_enters_the_band_and_allows_moving_away():
    q_min, q_max, margin, dt = -1.0, 1.0, 0.1, 0.01
    q = np.array([0.85, 0, 0, 0, 0, -0.5])
    qd = np.array([10.0, 1.0, 0, 0, 0, 0.0])
    out = S.joint_position_margin(q, qd, q_min, q_max, margin, dt)
    assert q[0] + out[0] * dt <= 0.9 + 1e-12
    np.testing.assert_allclose(out, qd * 0.5)  # whole vector scaled, direction kept
    # inside the band: moving towards the limit stops, moving away is untouched
    q_in = np.array([0.95, 0, 0, 0, 0, 0])
    assert np.all(S.joint_position_margin(q_in, [1.0, 0.5, 0, 0, 0, 0], q_min, q_max, margin, dt) == 0)
    away = np.array([-1.0, 0.5, 0, 0, 0, 0])
    np.testing.assert_array_equal(S.joint_position_margin(q_in, away, q_min, q_max, margin, dt), away)
    # lower side
    out = S.joint_position_margin([-0.85] * 6, [-10.0] + [0] * 5, q_min, q_max, margin, dt)
    assert -0.85 + out[0] * dt >= -0.9 - 1e-12


def test_margin_braking_distance_with_acceleration_limit():
    # with a_max, the speed towards a limit is small enough to stop before the band
    q = np.array([0.0] * 6)
    out = S.joint_position_margin(q, [3.0, 0, 0, 0, 0, 0], -1.0, 1.0, 0.1, 0.008, a_max=2.0)
    v = out[0]
    assert (v + 2.0 * 0.008 / 2) ** 2 / (2 * 2.0) == pytest.approx(0.9)  # discrete braking distance
    assert math.sqrt(2 * 2.0 * 0.9) - 0.01 < v < math.sqrt(2 * 2.0 * 0.9)
    # simulate: approach under the margin + acceleration limits never crosses the band
    qv, qd = 0.0, 0.0
    for _ in range(2000):
        cmd = S.joint_position_margin([qv] + [0] * 5, [3.0] + [0] * 5, -1.0, 1.0, 0.1, 0.008, a_max=2.0)
        qd = S.limit_acceleration(cmd, [qd] + [0] * 5, 2.0, 0.008)[0]
        qv += qd * 0.008
        assert qv <= 0.9 + 1e-9
    assert qv > 0.85  # it does get close


def test_margin_per_joint_limits_and_stationary():
    lo = [-6.28, -6.28, -3.14, -6.28, -6.28, -6.28]
    hi = [6.28, 6.28, 3.14, 6.28, 6.28, 6.28]
    out = S.joint_position_margin([0, 0, 3.0, 0, 0, 0], [0, 0, 5.0, 0, 0, 0], lo, hi, 0.1, 0.008)
    assert 3.0 + out[2] * 0.008 <= 3.04 + 1e-12
    np.testing.assert_array_equal(S.joint_position_margin([0] * 6, [0] * 6, lo, hi, 0.1, 0.008), np.zeros(6))


@pytest.mark.parametrize(
    'args',
    [
        ([NAN] + [0] * 5, [1] * 6, -1, 1, 0.1, 0.01),
        ([0] * 6, [INF] + [0] * 5, -1, 1, 0.1, 0.01),
        ([0] * 6, [1] * 6, NAN, 1, 0.1, 0.01),
        ([0] * 6, [1] * 6, -1, 1, NAN, 0.01),
        ([0] * 6, [1] * 6, -1, 1, 0.1, 0.0),
        ([0] * 6, [1] * 6, -1, 1, 1.5, 0.01),  # band covers the range
        ([0] * 6, [1] * 6, -1, 1, -0.1, 0.01),
    ],
)
def test_margin_rejects_bad_input(args):
    out = S.joint_position_margin(*args)
    assert out.shape == (6,) and np.all(out == 0)
    assert np.all(S.joint_position_margin([0] * 6, [1] * 6, -1, 1, 0.1, 0.01, a_max=NAN) == 0)


# ---- WorkspaceBox ---------------------------------------------------------------------------------
def test_workspace_box_clamps_and_reports():
    box = S.WorkspaceBox(-0.8, 0.8, -0.6, 0.6, 0.02, 1.0)
    p, hit = box.clamp([0.3, 0.1, 0.5])
    np.testing.assert_array_equal(p, [0.3, 0.1, 0.5])
    assert not hit and box.contains([0.3, 0.1, 0.5])
    p, hit = box.clamp([0.3, 0.1, -0.2])  # below the table top
    np.testing.assert_array_equal(p, [0.3, 0.1, 0.02])
    assert hit and not box.contains([0.3, 0.1, -0.2])
    p, hit = box.clamp([2.0, -2.0, 3.0])
    np.testing.assert_array_equal(p, [0.8, -0.6, 1.0])
    assert hit
    np.testing.assert_array_equal(box.lower, [-0.8, -0.6, 0.02])


@pytest.mark.parametrize('bad', [[NAN, 0, 0], [0, INF, 0], [0, 0], None, 'xyz'])
def test_workspace_box_rejects_bad_points(bad):
    box = S.WorkspaceBox(-0.8, 0.8, -0.6, 0.6, 0.02, 1.0)
    p, hit = box.clamp(bad)
    assert hit and np.all(p == 0) and p.shape == (3,)
    assert not box.contains(bad)


def test_workspace_box_rejects_bad_bounds():
    with pytest.raises(ValueError, match='z_min'):
        S.WorkspaceBox(-1, 1, -1, 1, 1.0, 0.5)
    with pytest.raises(ValueError):
        S.WorkspaceBox(-1, 1, -1, NAN, 0, 1)


@settings(max_examples=200, deadline=None)
@given(st.lists(finite, min_size=3, max_size=3))
def test_workspace_box_property(p):
    box = S.WorkspaceBox(-0.8, 0.8, -0.6, 0.6, 0.02, 1.0)
    c, hit = box.clamp(p)
    assert box.contains(c)
    assert hit == (not box.contains(p))


# ---- singularity_scale ------------------------------------------------------------------------
def test_singularity_scale_ramp():
    assert S.singularity_scale(0.0, 1e-4, 1e-3) == 0.0
    assert S.singularity_scale(1e-4, 1e-4, 1e-3) == 0.0
    assert S.singularity_scale(1e-3, 1e-4, 1e-3) == 1.0
    assert S.singularity_scale(0.5, 1e-4, 1e-3) == 1.0
    assert S.singularity_scale(0.55e-3, 1e-4, 1e-3) == pytest.approx(0.5)
    assert S.singularity_scale(0.325e-3, 1e-4, 1e-3) == pytest.approx(0.15625)  # smoothstep, C1 at the ends
    ws = np.linspace(0, 2e-3, 201)
    f = [S.singularity_scale(w, 1e-4, 1e-3) for w in ws]
    assert all(b >= a for a, b in zip(f, f[1:])) and all(0 <= x <= 1 for x in f)


@pytest.mark.parametrize(
    'args',
    [
        (NAN, 1e-4, 1e-3),
        (INF, 1e-4, 1e-3),
        (0.5, NAN, 1e-3),
        (0.5, 1e-3, 1e-4),
        (0.5, 1e-3, 1e-3),
        (None, 1e-4, 1e-3),
        (0.5, -1, 1),
    ],
)
def test_singularity_scale_rejects_bad_input(args):
    assert S.singularity_scale(*args) == 0.0


# ---- decelerate_to_rest -----------------------------------------------------------------------
def test_decelerate_to_rest_within_acceleration_and_direction_kept():
    qd = np.array([1.0, -0.5, 0.2, 0, 0, 0.8])
    a, dt = np.array([2.0, 2.0, 2.0, 3.0, 3.0, 3.0]), 0.008
    steps = 0
    while np.any(qd != 0) and steps < 1000:
        nxt = S.decelerate_to_rest(qd, a, dt)
        assert np.all(np.abs(nxt - qd) <= a * dt + 1e-12)
        assert np.all(np.abs(nxt) <= np.abs(qd))
        if np.any(nxt != 0):
            np.testing.assert_allclose(nxt / np.linalg.norm(nxt), qd / np.linalg.norm(qd))
        qd = nxt
        steps += 1
    assert steps == math.ceil(1.0 / 2.0 / dt)  # joint 0 is the slowest to stop: 0.5 s
    np.testing.assert_array_equal(S.decelerate_to_rest(np.zeros(6), 2.0, dt), np.zeros(6))


@pytest.mark.parametrize(
    'args',
    [
        ([NAN] * 6, 2.0, 0.008),
        ([1] * 6, NAN, 0.008),
        ([1] * 6, 0.0, 0.008),
        ([1] * 6, 2.0, -0.008),
        ([1] * 6, [2.0] * 5, 0.008),
    ],
)
def test_decelerate_rejects_bad_input(args):
    out = S.decelerate_to_rest(*args)
    assert out.shape == (6,) and np.all(out == 0)


# ---- Limits and the combined pipeline ------------------------------------------------------------
def test_limits_defaults_from_reference():
    lim = S.Limits()
    assert lim.qd_max == (math.pi,) * 6  # 180 deg/s, UR5 manual (URD-n yaml)
    assert lim.a_max == (3.15, 3.15, 3.15, 3.2, 3.2, 3.2)  # kinetic MoveIt joint_limits.yaml
    assert lim.q_min[2] == -math.pi and lim.q_max[2] == math.pi
    assert lim.q_min[0] == -2 * math.pi and lim.q_max[5] == 2 * math.pi


@pytest.mark.parametrize(
    'kw, name',
    [
        (dict(qd_max=(1.0,) * 5), 'qd_max'),
        (dict(a_max=(0.0,) * 6), 'a_max'),
        (dict(q_margin=-0.1), 'q_margin'),
        (dict(q_margin=4.0), 'q_min'),
        (dict(w_stop=1e-3, w_slow=1e-4), 'w_stop'),
        (dict(qd_max=(NAN,) * 6), 'qd_max'),
    ],
)
def test_limits_validation_names_the_field(kw, name):
    with pytest.raises(ValueError, match=name):
        S.Limits(**kw)


def test_limit_joint_speed_pipeline():
    lim = S.Limits()
    q = [0.0, -1.5, 1.5, -1.5, 1.5, 0.0]
    dt = 0.008
    out, rep = S.limit_joint_speed([10.0, 0, 0, 0, 0, 0], q, [0.0] * 6, lim, dt, manipulability=0.03)
    assert out[0] == pytest.approx(3.15 * dt) and not rep.rejected and rep.accel_limited
    # steady state: speed limit
    prev = np.array([math.pi, 0, 0, 0, 0, 0])
    out, rep = S.limit_joint_speed([10.0, 0, 0, 0, 0, 0], q, prev, lim, dt, manipulability=0.03)
    assert out[0] == pytest.approx(math.pi) and rep.velocity * rep.margin == pytest.approx(math.pi / 10)
    # near a singularity the command shrinks
    out, rep = S.limit_joint_speed([0.01] * 6, q, [0.01] * 6, lim, dt, manipulability=0.5e-4)
    assert rep.singularity == 0.0
    assert np.all(np.abs(out - 0.01) <= np.array(lim.a_max) * dt + 1e-12)
    # bad input: decelerate from the previous command, never jump to garbage
    out, rep = S.limit_joint_speed([NAN] * 6, q, [1.0] + [0] * 5, lim, dt)
    assert rep.rejected and 0 < out[0] < 1.0 and np.all(np.isfinite(out))
    out, rep = S.limit_joint_speed([1.0] * 6, q, [NAN] * 6, lim, dt)
    assert not rep.rejected and np.all(np.isfinite(out)) and np.all(np.abs(out) <= 3.2 * dt + 1e-12)
    out, rep = S.limit_joint_speed([1.0] * 6, q, [0] * 6, lim, NAN)
    assert rep.rejected and np.all(out == 0)
