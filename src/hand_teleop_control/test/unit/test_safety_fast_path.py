"""The scalar paths of safety.limit_joint_speed / decelerate_to_rest give exactly what the numpy
functions give (same floating-point operations in the same order), over randomized input that
reaches every branch: singularity slow-down, joint margins and braking, speed and acceleration
limits, joints at rest, positions inside or beyond the bands."""

import math

import numpy as np
import pytest

from hand_teleop_control import safety as S

N_CASES = 20000


def _random_limits(rng):
    if rng.random() < 0.3:
        return S.Limits()
    lo = -rng.uniform(0.5, 2 * math.pi, 6)
    hi = rng.uniform(0.5, 2 * math.pi, 6)
    w_stop = rng.uniform(0.0, 1e-3)
    return S.Limits(
        qd_max=tuple(rng.uniform(0.05, 4.0, 6)),
        a_max=tuple(rng.uniform(0.1, 50.0, 6)),
        q_min=tuple(lo),
        q_max=tuple(hi),
        q_margin=float(rng.uniform(0.0, 0.2)),
        w_stop=w_stop,
        w_slow=w_stop + rng.uniform(1e-5, 1e-2),
    )


def _random_case(rng):
    lim = _random_limits(rng)
    lo, hi = np.array(lim.q_min), np.array(lim.q_max)
    kind = rng.integers(4)
    if kind == 0:  # anywhere in range
        q = rng.uniform(lo, hi)
    elif kind == 1:  # close to a limit (inside, in or beyond the margin band)
        side = rng.random(6) < 0.5
        off = rng.uniform(-0.05, lim.q_margin + 0.3, 6)
        q = np.where(side, lo + off, hi - off)
    elif kind == 2:  # exactly on a band edge
        q = np.where(rng.random(6) < 0.5, lo + lim.q_margin, hi - lim.q_margin)
    else:
        q = rng.uniform(lo - 0.5, hi + 0.5)
    scale = 10.0 ** rng.uniform(-4, 1.5)
    cmd = rng.normal(0.0, scale, 6)
    cmd[rng.random(6) < 0.2] = 0.0  # joints at rest
    if rng.random() < 0.05:
        cmd[:] = 0.0
    prev = cmd + rng.normal(0.0, 10.0 ** rng.uniform(-4, 0.5), 6) if rng.random() < 0.8 else np.zeros(6)
    dt = float(rng.choice([0.008, rng.uniform(1e-4, 0.008), rng.uniform(0.008, 0.2)]))
    manip = None if rng.random() < 0.3 else float(10.0 ** rng.uniform(-5, -1))
    return cmd, q, prev, lim, dt, manip


def _same(a, b):
    return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b)


def test_limit_joint_speed_scalar_equals_numpy():
    rng = np.random.default_rng(20261212)
    hits = dict(singularity=0, margin=0, velocity=0, accel=0)
    for _ in range(N_CASES):
        cmd, q, prev, lim, dt, manip = _random_case(rng)
        ref, rep_ref = S._limit_joint_speed_numpy(cmd, q, prev, lim, dt, manip)
        out, rep = S._limit_joint_speed_scalar(cmd.tolist(), q.tolist(), prev.tolist(), lim, lim._fast, dt, manip)
        assert _same(out, ref), (cmd, q, prev, lim, dt, manip, out, ref)
        assert rep == rep_ref, (cmd, q, prev, lim, dt, manip, rep, rep_ref)
        # the public entry point gives the same
        out2, rep2 = S.limit_joint_speed(cmd, q, prev, lim, dt, manip)
        assert _same(out2, ref) and rep2 == rep_ref
        hits['singularity'] += rep.singularity < 1.0
        hits['margin'] += rep.margin < 1.0
        hits['velocity'] += rep.velocity < 1.0
        hits['accel'] += rep.accel_limited
    # every limit was exercised many times
    assert min(hits.values()) > N_CASES // 50, hits


def test_limit_joint_speed_takes_the_scalar_path_for_control_input(monkeypatch):
    def numpy_path(*a, **k):
        raise AssertionError('numpy path taken')

    lim = S.Limits()
    q = np.array([0.0, -1.5, 1.5, -1.5, 1.5, 0.0])
    monkeypatch.setattr(S, '_limit_joint_speed_numpy', numpy_path)
    S.limit_joint_speed(np.full(6, 0.5), q, np.zeros(6), lim, 0.008, 0.02)
    S.limit_joint_speed([0.5, 0, 0, 0, 0, 1], q.tolist(), (0.0,) * 6, lim, 0.008)


@pytest.mark.parametrize(
    'args',
    [
        ([float('nan')] + [0.0] * 5, [0.0] * 6, [0.0] * 6, 0.008),  # non-finite command
        ([0.1] * 6, [0.0] * 5, [0.0] * 6, 0.008),  # short q
        ([0.1] * 6, [0.0] * 6, [float('inf')] * 6, 0.008),  # bad previous command
        ([0.1] * 6, [0.0] * 6, [0.0] * 6, 0.0),  # bad dt
        ([0.1] * 6, [0.0] * 6, [1e308] * 6, 0.008),  # finite, sum overflows
        (np.full(6, 0.1, dtype=np.float32), [0.0] * 6, [0.0] * 6, 0.008),
        ('abcdef', [0.0] * 6, [0.0] * 6, 0.008),
    ],
)
@pytest.mark.filterwarnings('ignore::RuntimeWarning')  # the overflow case: numpy's own behaviour
def test_unusual_input_goes_through_the_numpy_path(args):
    cmd, q, prev, dt = args
    out, rep = S.limit_joint_speed(cmd, q, prev, S.Limits(), dt)
    ref, rep_ref = S._limit_joint_speed_numpy(cmd, q, prev, S.Limits(), dt)
    assert _same(out, ref) and rep == rep_ref


def test_decelerate_to_rest_scalar_equals_numpy():
    rng = np.random.default_rng(7)
    for _ in range(N_CASES // 4):
        p = rng.normal(0.0, 10.0 ** rng.uniform(-4, 0.5), 6)
        p[rng.random(6) < 0.2] = 0.0
        a = tuple(rng.uniform(0.1, 50.0, 6)) if rng.random() < 0.7 else float(rng.uniform(0.1, 50.0))
        dt = float(rng.uniform(1e-4, 0.05))
        for prev in (p, p.tolist()):
            assert _same(S.decelerate_to_rest(prev, a, dt), S._decelerate_to_rest_numpy(prev, a, dt))
    for a in (float('inf'), float('nan'), 0.0, -1.0, 3, (3.0,) * 5, (1.0, 1.0, 1.0, 1.0, 1.0, 0.0)):
        p = np.full(6, 0.3)
        assert _same(S.decelerate_to_rest(p, a, 0.008), S._decelerate_to_rest_numpy(p, a, 0.008))
