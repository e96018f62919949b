"""One-Euro filters: pass-through switch, jitter reduction, low lag on fast motion, robustness."""

import math

import numpy as np
import pytest

from hand_teleop_control.filters import OneEuroParams, OneEuroPosition, OneEuroRotation, smoothing_factor
from hand_teleop_kinematics import so3

RATE = 100.0  # Hz, Leap-like frame rate
POS = OneEuroParams(min_cutoff=2.0, beta=40.0, d_cutoff=1.0)
ROT = OneEuroParams(min_cutoff=2.0, beta=4.0, d_cutoff=1.0)


def test_smoothing_factor_limits():
    assert 0.0 < smoothing_factor(1.0, 0.01) < smoothing_factor(10.0, 0.01) < 1.0
    assert smoothing_factor(1.0, 1e6) == pytest.approx(1.0, abs=1e-5)


def test_disabled_is_pass_through():
    f = OneEuroPosition(OneEuroParams(enabled=False))
    rng = np.random.default_rng(0)
    for i in range(20):
        x = rng.normal(size=3)
        np.testing.assert_array_equal(f(x, i / RATE), x)
    r = OneEuroRotation(OneEuroParams(enabled=False))
    R = so3.exp([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(r(R, 0.0), R)
    np.testing.assert_array_equal(r(R.T, 0.01), R.T)


def test_jitter_at_rest_is_reduced():
    rng = np.random.default_rng(1)
    f = OneEuroPosition(POS)
    raw, out = [], []
    for i in range(400):
        x = np.array([0.1, 0.2, 0.3]) + rng.normal(scale=0.001, size=3)  # 1 mm noise
        raw.append(x)
        out.append(f(x, i / RATE))
    raw, out = np.array(raw[100:]), np.array(out[100:])
    assert out.std(axis=0).max() < 0.5 * raw.std(axis=0).min()
    np.testing.assert_allclose(out.mean(axis=0), [0.1, 0.2, 0.3], atol=5e-4)


def test_fast_motion_lags_little():
    # 0.5 m/s ramp: the One-Euro lag must be far below a 40-sample moving average (~0.2 s * v).
    f = OneEuroPosition(POS)
    v = np.array([0.5, 0.0, 0.0])
    err = 0.0
    for i in range(100):
        t = i / RATE
        y = f(v * t, t)
        err = np.linalg.norm(y - v * t)
    ma_lag = 0.5 * (40 - 1) / RATE * 0.5  # moving average of 40 samples lags 19.5 frames
    assert err < 0.01  # < 10 mm (~20 ms at 0.5 m/s)
    assert err < 0.15 * ma_lag


def test_step_converges_and_no_overshoot():
    f = OneEuroPosition(POS)
    f(np.zeros(3), 0.0)
    ys = [f(np.array([0.05, 0.0, 0.0]), i / RATE)[0] for i in range(1, 200)]
    assert max(ys) <= 0.05 + 1e-12
    assert ys[-1] == pytest.approx(0.05, abs=1e-4)
    assert all(b >= a - 1e-15 for a, b in zip(ys, ys[1:]))


def test_timestamps_and_reset():
    f = OneEuroPosition(POS)
    f(np.zeros(3), 1.0)
    y1 = f(np.array([0.01, 0, 0]), 1.01)
    np.testing.assert_array_equal(f(np.array([1.0, 0, 0]), 1.01), y1)  # same stamp: ignored
    np.testing.assert_array_equal(f(np.array([1.0, 0, 0]), 1.0), y1)  # older stamp: ignored
    np.testing.assert_array_equal(f(np.array([2.0, 0, 0]), 5.0), [2.0, 0, 0])  # gap: restart
    with pytest.raises(ValueError):
        f(np.array([math.nan, 0, 0]), 6.0)
    with pytest.raises(ValueError):
        f(np.zeros(3), math.inf)
    f.reset()
    np.testing.assert_array_equal(f(np.array([3.0, 0, 0]), 0.0), [3.0, 0, 0])


@pytest.mark.parametrize('kw', [dict(min_cutoff=0.0), dict(beta=-1.0), dict(d_cutoff=math.nan), dict(reset_after=0.0)])
def test_bad_params(kw):
    with pytest.raises(ValueError):
        OneEuroParams(**kw)


def test_rotation_filter_noise_and_tracking():
    rng = np.random.default_rng(2)
    f = OneEuroRotation(ROT)
    R0 = so3.exp([0.3, -0.2, 0.5])
    raw_err, out_err = [], []
    for i in range(300):
        R = R0 @ so3.exp(rng.normal(scale=0.01, size=3))
        Y = f(R, i / RATE)
        np.testing.assert_allclose(Y.T @ Y, np.eye(3), atol=1e-9)
        assert np.linalg.det(Y) == pytest.approx(1.0)
        if i > 100:
            raw_err.append(so3.angle_between(R, R0))
            out_err.append(so3.angle_between(Y, R0))
    assert np.mean(out_err) < 0.5 * np.mean(raw_err)
    # Fast rotation (2 rad/s about z): small lag.
    f.reset()
    for i in range(100):
        t = i / RATE
        Y = f(so3.exp([0, 0, 2.0 * t]), t)
    assert so3.angle_between(Y, so3.exp([0, 0, 2.0 * t])) < 0.05
    with pytest.raises(ValueError):
        f(np.full((3, 3), math.nan), 10.0)


def test_so3_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(200):
        rv = rng.normal(size=3)
        rv *= rng.uniform(0, math.pi - 1e-3) / np.linalg.norm(rv)
        np.testing.assert_allclose(so3.log(so3.exp(rv)), rv, atol=1e-8)
    np.testing.assert_allclose(so3.log(so3.exp([0, 0, math.pi])), [0, 0, math.pi], atol=1e-8)
    np.testing.assert_allclose(so3.log(np.eye(3)), [0, 0, 0], atol=1e-15)
