"""Prediction in the arm law (control_laws.ArmController, prediction_time): a hand moving at a
steady speed is tracked without the lag of the filters and the frame spreading; a hand that stops
leaves the arm at its final pose; noise is not amplified; limits that drop motion do not make
the lead's retraction shorten the stroke. Hands go through the nodes' One-Euro filters (the
shipped defaults) unless said otherwise."""

import dataclasses
import math

import numpy as np
import pytest
from arm_sim import ArmSim, left_hand

from hand_teleop_control import control_params as cp
from hand_teleop_control import safety
from hand_teleop_control.control_laws import MANIPULATING, REACHING
from hand_teleop_control.filters import OneEuroPosition, OneEuroRotation
from hand_teleop_control.hand_mapping import MappedHand
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as kin

R_CFG = cp.shipped_arm_config(REACHING)
OFF = dataclasses.replace(R_CFG, prediction_time=0.0)
FRAME = 1.0 / 110.0  # s, Leap-like frame interval


def defaults(name):
    return getattr(cp.shipped_arm_params(REACHING), name)


def filtered(sim):
    """The nodes' One-Euro filters (shipped YAML) on the mapped hand, like HandPipeline."""
    pp, rp = cp.filter_params_from(cp.shipped_arm_params(REACHING))
    pos, rot = OneEuroPosition(pp), OneEuroRotation(rp)

    def post(mh, t):
        R = rot(mh.rotation, t)
        return MappedHand(mh.side, pos(mh.position, t), R, R, mh.grab_strength, mh.pinch_strength, mh.stamp)

    sim.post = post
    return sim


def forward_hand(s_of_t, noise=0.0, seed=3):
    """Palm along Unity +z (base_link +x) by s(t) m; optional white noise (std, m) on it."""
    rng = np.random.default_rng(seed)

    def fn(t):
        n = rng.normal(0.0, noise, 3) if noise > 0.0 else 0.0
        return left_hand(np.array([0.0, 0.2, 0.0]) + np.array([0.0, 0.0, s_of_t(t)]) + n, stamp=100.0 + t)

    return fn


def record(sim, duration, fn):
    """Run, returning (t, base_link x of tool0 from its start) at every step."""
    x0 = sim.tool()[0, 3]
    sim.trace = []
    sim.run(duration, fn, FRAME)
    return np.array([(t, kin.forward(q)[0, 3] - x0) for t, q in sim.trace])


def steady(t, v=0.25, t0=0.2, ramp=0.3):
    """0 until t0, smooth ramp to v over `ramp` s, then v."""
    tt = max(0.0, t - t0)
    return v * tt * tt / (2 * ramp) if tt < ramp else v * ramp / 2 + v * (tt - ramp)


def lag_of(cfg, v=0.25, ramp=1.0):
    """Time shift (s) that best aligns the arm's x with the palm's over the steady part, and the
    RMS error (m) at no shift. The palm ramps up to v over `ramp` s (as bench_tracking's circle)."""
    sim = filtered(ArmSim(cfg))
    tx = record(sim, ramp + 0.8, forward_hand(lambda t: steady(t, v, ramp=ramp)))
    sel = tx[:, 0] > ramp + 0.4
    t, x = tx[sel, 0], tx[sel, 1]
    lags = np.arange(-0.02, 0.05, 0.001)
    # (the first frame, t = 0, only anchors; the palm has not moved then)
    err = [np.sqrt(np.mean((x - np.array([steady(u - L, v, ramp=ramp) for u in t])) ** 2)) for L in lags]
    return float(lags[int(np.argmin(err))]), float(err[int(np.argmin(np.abs(lags)))])


def test_steady_hand_is_tracked_without_lag():
    # measured: 20 ms / 5.1 mm without, -3 ms / 0.9 mm with. A 3x faster ramp-up leaves 6 ms
    # (1.6 mm): what the acceleration limiter held back is within the braking share, not made up.
    lag_on, rms_on = lag_of(R_CFG)
    lag_off, rms_off = lag_of(OFF)
    assert lag_off > 0.015  # One-Euro + frame interval + limiter
    assert abs(lag_on) <= 0.004 and rms_on < 0.001
    assert rms_off > 4 * rms_on


def min_jerk(D, T, t0=0.2):
    def s(t):
        u = min(1.0, max(0.0, (t - t0) / T))
        return D * (10 * u**3 - 15 * u**4 + 6 * u**5)

    return s


@pytest.mark.parametrize('D,T', [(0.06, 0.5), (0.03, 0.25), (0.10, 1.0)])
def test_hand_that_stops_leaves_the_arm_at_its_final_pose(D, T):
    sim = filtered(ArmSim(R_CFG))
    tx = record(sim, T + 1.5, forward_hand(min_jerk(D, T)))
    final = D - min_jerk(D, T)(FRAME)  # the first frame only anchors
    assert tx[:, 1].max() - final < 0.001  # no overshoot beyond ~1 mm
    assert abs(tx[-1, 1] - final) < 0.001  # rests at the hand's final pose
    assert np.all(np.abs(sim.commands[-1][1].velocities) < 1e-9)
    acc = [
        np.max(np.abs(c1.velocities - c0.velocities)) / min(max(t1 - t0, 1e-4), R_CFG.dt)
        for (t0, c0), (t1, c1) in zip(sim.commands, sim.commands[1:])
    ]
    assert max(acc) <= max(R_CFG.limits.a_max) + 1e-6


def test_stop_dead_keeps_the_hand_motion():
    # An unfiltered palm stopping dead at 0.1 m/s: the arm cannot stop at once (a_max), it brakes
    # past the hand by about the lead and comes back; it ends where the paper's law ends.
    fn = forward_hand(lambda t: 0.1 * min(t, 0.8))
    ends = []
    for cfg in (R_CFG, OFF):
        sim = ArmSim(cfg)
        tx = record(sim, 1.6, fn)
        ends.append(tx[-1, 1])
        assert np.all(np.abs(sim.commands[-1][1].velocities) < 1e-9)
    assert ends[0] == pytest.approx(ends[1], abs=0.001)


def clipped(sim):
    """Cycles whose joint speed change reached the acceleration limit."""
    a = max(R_CFG.limits.a_max)
    return sum(
        np.max(np.abs(c1.velocities - c0.velocities)) >= 0.999 * a * min(max(t1 - t0, 1e-4), R_CFG.dt)
        for (t0, c0), (t1, c1) in zip(sim.commands, sim.commands[1:])
    )


@pytest.mark.parametrize('v', [0.0, 0.1])
def test_noise_is_not_amplified_into_limit_clipping(v):
    # Leap-like 0.3 mm white noise on the palm, at rest and moving.
    runs = {}
    for name, cfg in (('on', R_CFG), ('off', OFF)):
        sim = filtered(ArmSim(cfg))
        tx = record(sim, 2.0, forward_hand(lambda t: steady(t, v), noise=0.0003))
        sel = tx[:, 0] > 1.0
        resid = tx[sel, 1] - np.polyval(np.polyfit(tx[sel, 0], tx[sel, 1], 1), tx[sel, 0])
        runs[name] = (clipped(sim), float(np.std(resid)))
    assert runs['on'][0] <= 1.1 * runs['off'][0] + 5
    # the lead passes some of the velocity noise of a moving hand (measured at 0.1 m/s: 0.27 vs
    # 0.20 mm std, clipped cycles 403 vs 400 of 441); at rest the speed floor keeps it out
    assert runs['on'][1] <= (1.2 if v == 0.0 else 2.0) * runs['off'][1] + 2e-5


def test_limit_dropped_lead_is_not_taken_back():
    # A slow arm (joint speed limit) falls beyond the leash: the reference drops motion. The lead
    # dropped with it must not be retracted later, or the stroke would end shorter than without
    # prediction.
    lim = safety.Limits(qd_max=(0.08,) * 6, a_max=(3.0,) * 6, w_stop=0.002, w_slow=0.01)
    ends = []
    for cfg in (R_CFG, OFF):
        sim = filtered(ArmSim(dataclasses.replace(cfg, limits=lim)))
        tx = record(sim, 2.5, forward_hand(min_jerk(0.12, 0.6)))
        assert any('tracking_limit' in c.events for _, c in sim.commands)
        ends.append(tx[-1, 1])
    assert ends[0] >= ends[1] - 0.001


def test_rotation_is_predicted_too():
    # Manipulating: the hand yaws at a steady rate; with prediction the tool follows with little lag.
    W = 0.5  # rad/s (a faster ramp is acceleration-limited)

    def fn(t):
        a = steady(t, W, ramp=0.5)  # rad
        return left_hand([0.0, 0.2, 0.0], grab=0.0, direction=(math.sin(a), 0.0, math.cos(a)), stamp=1.0 + t)

    def lag(cfg):
        sim = filtered(ArmSim(cfg))
        R0 = sim.tool()[:3, :3]
        sim.trace = []
        sim.run(1.4, fn, FRAME)
        t = np.array([t for t, _ in sim.trace])
        a = np.array([-so3.log(kin.forward(q)[:3, :3] @ R0.T)[2] for _, q in sim.trace])
        sel = t > 1.0
        lags = np.arange(-0.02, 0.06, 0.001)
        err = [np.mean((a[sel] - np.array([steady(u - L, W, ramp=0.5) for u in t[sel]])) ** 2) for L in lags]
        return float(lags[int(np.argmin(err))])

    # at 0.5 rad/s the rotation filter alone lags ~40 ms (cutoff 2 + 4 * 0.5 Hz); the lead takes
    # prediction_time off the lag and never runs ahead
    cfg = cp.shipped_arm_config(MANIPULATING)
    off, on = lag(dataclasses.replace(cfg, prediction_time=0.0)), lag(cfg)
    assert off - on >= 0.8 * cfg.prediction_time
    assert on >= -0.004


def test_prediction_config():
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, prediction_time=-0.01)
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, prediction_time=0.2)
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, prediction_cutoff=0.0)
    assert defaults('prediction_time') == R_CFG.prediction_time
    assert defaults('prediction_cutoff') == R_CFG.prediction_cutoff
