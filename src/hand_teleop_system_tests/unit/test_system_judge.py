"""Unit tests of the system tests' verdict arithmetic (src/hand_teleop_system_tests/system/judge.py),
no ROS: each verdict must pass on a good synthetic record and fail on a bad one."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'system'))
import judge  # noqa: E402

TARGET = (0.50, -0.20, 0.0575)


def canister_record(lift=0.10, hold=2.8, end_xy=(0.50, -0.20), dt=0.02, z0=0.0575, topple=False, carry=3.0):
    """Canister centre: rests at (0.6, 0.25), rises by `lift` for `hold` s, is carried, put down."""
    t, p = [], []
    x0, y0 = 0.60, 0.25
    phases = [
        (2.0, lambda s: (x0, y0, z0)),
        (1.0, lambda s: (x0, y0, z0 + lift * s)),
        (hold, lambda s: (x0, y0, z0 + lift)),
        (carry, lambda s: (x0 + (end_xy[0] - x0) * s, y0 + (end_xy[1] - y0) * s, z0 + lift)),
        (1.0, lambda s: (end_xy[0], end_xy[1], z0 + lift * (1 - s))),
        (3.0, lambda s: (end_xy[0], end_xy[1], z0 - (0.025 if topple else 0.0))),
    ]
    tt = 0.0
    for dur, f in phases:
        n = int(round(dur / dt))
        for k in range(n):
            t.append(tt + k * dt)
            p.append(f(k / n))
        tt += dur
    return np.array(t), np.array(p)


def test_pick_and_place_success():
    t, p = canister_record()
    v = judge.pick_and_place(t, p, TARGET)
    assert v['ok'] and v['lifted_ok'] and v['placed_ok']
    assert v['hold'] >= 2.0
    assert v['place_distance'] < 1e-6


@pytest.mark.parametrize(
    'kw,failing',
    [
        (dict(lift=0.04), 'lifted_ok'),  # not 5 cm
        (dict(hold=0.3, carry=0.3), 'lifted_ok'),  # above 5 cm for 1.6 s only
        (dict(end_xy=(0.535, -0.20)), 'placed_ok'),  # 3.5 cm off
        (dict(topple=True), 'placed_ok'),  # lying on its side
    ],
)
def test_pick_and_place_failures(kw, failing):
    t, p = canister_record(**kw)
    v = judge.pick_and_place(t, p, TARGET)
    assert not v[failing]
    assert not v['ok']


def test_place_within_tolerance_passes():
    t, p = canister_record(end_xy=(0.525, -0.20))
    assert judge.pick_and_place(t, p, TARGET)['ok']


def test_never_lifted_is_not_placed_even_at_target():
    t = np.arange(0, 10, 0.02)
    p = np.tile([0.50, -0.20, 0.0575], (len(t), 1))
    v = judge.pick_and_place(t, p, TARGET)
    assert not v['ok'] and not v['lifted_ok']


def stop_record(v0=0.3, t_fault=1.0, hold_after=0.03, decel=40.0, dt=0.008, noise=0.0):
    t = np.arange(0.0, 2.0, dt)
    v = np.where(t < t_fault + hold_after, v0, np.maximum(0.0, v0 - decel * (t - t_fault - hold_after)))
    qd = np.zeros((len(t), 6))
    qd[:, 0] = v + noise * np.sin(t * 900.0)
    return t, qd


def test_time_to_rest_measures_hold_and_braking():
    t, qd = stop_record()
    d, v_ref = judge.time_to_rest(t, qd, 1.0, threshold=0.01)
    # 30 ms hold + 0.29/40 s braking to below 0.01 rad/s, rounded up to the next 8 ms sample
    assert v_ref == pytest.approx(0.3)
    assert 0.03 + 0.29 / 40.0 - 1e-9 <= d <= 0.03 + 0.29 / 40.0 + 0.008 + 1e-9


def test_time_to_rest_none_when_it_keeps_moving():
    t = np.arange(0, 2, 0.008)
    qd = np.full((len(t), 6), 0.2)
    assert judge.time_to_rest(t, qd, 1.0)[0] is None


def test_time_to_rest_requires_staying_at_rest():
    t, qd = stop_record()
    qd[(t > 1.2) & (t < 1.3), 2] = 0.05  # moves again after a brief dip
    d, _ = judge.time_to_rest(t, qd, 1.0, threshold=0.01, hold=0.3)
    assert d is not None and d >= 0.3


def test_speed_violations():
    t = np.arange(0, 1, 0.01)
    qd = np.zeros((len(t), 6))
    qd[50, 2] = 1.55
    assert judge.speed_violations(t, qd, [1.0, 1.0, 1.5, 2, 2, 2], tol=0.05) == []
    qd[60, 0] = 1.2
    bad = judge.speed_violations(t, qd, [1.0, 1.0, 1.5, 2, 2, 2], tol=0.05)
    assert [(j, round(v, 3)) for _, j, v in bad] == [(0, 1.2)]


def test_acceleration_violations_ramp_ok_step_not():
    t = np.arange(0, 1, 0.008)
    ramp = np.clip((t - 0.2) * 3.0, 0, 0.6)  # 3 rad/s^2
    qd = np.zeros((len(t), 6))
    qd[:, 1] = ramp
    av, peaks = judge.acceleration_violations(t, qd, [3.0] * 6)
    assert av == [] and peaks[1] == pytest.approx(3.0, rel=0.05)
    qd[t > 0.7, 1] = 0.0  # 0.6 rad/s dropped in one sample
    av, _ = judge.acceleration_violations(t, qd, [3.0] * 6)
    assert av and all(j == 1 for _, j, _ in av)
    # ... unless that time is an excluded (commanded emergency stop) window
    av, _ = judge.acceleration_violations(t, qd, [3.0] * 6, exclude=[(0.68, 0.75)])
    assert av == []


def test_acceleration_robust_to_bunched_stamps():
    """A catch-up burst: samples stamped 1 ms apart although 8 ms of motion passed between them."""
    t = np.arange(0, 1, 0.008)
    qd = np.zeros((len(t), 6))
    qd[:, 0] = np.clip(t * 2.0, 0, 1.0)  # 2 rad/s^2 in the simulator's time
    tb = t.copy()
    burst = (t > 0.3) & (t < 0.35)
    tb[burst] = 0.3 + (t[burst] - 0.3) / 8.0
    tb[t >= 0.35] -= 0.05 * 7 / 8  # later samples keep their spacing
    av, _ = judge.acceleration_violations(np.sort(tb), qd, [3.0] * 6, tol=2.0)
    assert av == [] or max(v for _, _, v in av) < 3.0 * 8


def test_lowest_gripper_z_pointing_down_and_horizontal():
    # tool0 z pointing down (rotation pi about x): TCP 0.1525 m below tool0
    q_down = (1.0, 0.0, 0.0, 0.0)
    low = judge.lowest_gripper_z(np.array([[0.5, 0.0, 0.30]]), np.array([q_down]))
    assert low[0] == pytest.approx(0.30 - 0.1525)
    # identity (tool0 z up): lowest point is the palm box bottom at tool0 z + 0
    low = judge.lowest_gripper_z(np.array([[0.5, 0.0, 0.30]]), np.array([(0, 0, 0, 1.0)]))
    assert low[0] == pytest.approx(0.30)


def test_longest_true_run():
    t = np.arange(0, 10, 0.1)
    mask = (t > 1) & (t < 3.05) | (t > 5) & (t < 5.5)
    assert judge.longest_true_run(t, mask) == pytest.approx(1.9, abs=1e-9)
    assert judge.longest_true_run(t, np.zeros(len(t), bool)) == 0.0


def test_max_step():
    t = np.arange(0, 1, 0.01)
    x = np.column_stack([t, np.zeros_like(t), np.zeros_like(t)])
    x[50:] += [0.05, 0, 0]
    step, at = judge.max_step(t, x)
    assert step == pytest.approx(0.06) and at == pytest.approx(0.5)
    step, _ = judge.max_step(t, x, window=(0.6, 0.9))
    assert step == pytest.approx(0.01)


def test_physics_time_takes_out_a_dropped_backlog():
    """A 100 ms freeze between samples 2 and 3: the simulator dropped it, 8 ms of physics passed."""
    t = np.array([0.0, 0.008, 0.016, 0.116, 0.124])
    sim = np.array([4.000, 4.008, 4.016, 4.024, 4.032])
    tp, t_ref = judge.physics_time(t, 0.010, t, sim, 0.008)
    assert np.allclose(tp, sim)
    assert abs(t_ref - 4.010) < 1e-12
    _, t_late = judge.physics_time(t, 0.2, t, sim, 0.008)  # at most one period after the last sample
    assert abs(t_late - (4.032 + 0.008)) < 1e-12


def test_stop_time_on_a_slow_simulator():
    """27 % real time: samples 29.6 ms apart on the stamps, 8 ms of physics each. The arm brakes
    from 0.3 rad/s at 40 rad/s^2 after 30 ms of physics: at rest after 30 + 7.25 ms (+ < 8 ms)."""
    t_sim, qd = stop_record(t_fault=1.0)
    stamps = 100.0 + t_sim * (0.0296 / 0.008)
    t_fault = 100.0 + 1.0 * (0.0296 / 0.008) + 0.001  # 1 ms after the sample of t_sim = 1.0
    tp, tf = judge.physics_time(stamps, t_fault, stamps[::-1], t_sim[::-1], 0.008)  # any order
    assert tf == pytest.approx(1.001)
    d, _ = judge.time_to_rest(tp, qd, tf)
    assert 0.03 + 0.29 / 40.0 - 0.001 - 1e-9 <= d <= 0.03 + 0.29 / 40.0 + 0.008
    wall, _ = judge.time_to_rest(stamps, qd, t_fault)
    assert wall > 0.1  # the stamps would have failed it


def test_simulated_times_lost_pairs():
    t = np.arange(10) * 0.02 + 50.0  # stamps (slow simulator)
    sim = np.arange(10) * 0.008 + 3.0
    keep = np.ones(10, bool)
    keep[[0, 4, 5, 9]] = False  # /sim/time of samples 0, 4, 5, 9 lost
    out = judge.simulated_times(t, t[keep], sim[keep], 0.008)
    assert np.allclose(out[1:9], sim[1:9])  # recovered: no truth sample lost between 3 and 6
    # ends: counted in wall time, which can only lengthen a span
    assert out[0] == pytest.approx(sim[1] - 0.02) and out[9] == pytest.approx(sim[8] + 0.02)
    assert np.all(np.diff(out) > 0)
    # a truth sample lost too (samples 4 and 5 absent from the joint states): unknown -> loud failure
    js = np.delete(np.arange(10), [5])
    with pytest.raises(ValueError, match='lost'):
        judge.simulated_times(t[js], t[keep], sim[keep], 0.008)
    with pytest.raises(ValueError, match='no /sim/time'):
        judge.simulated_times(t, [], [], 0.008)


def test_acceleration_on_simulated_time():
    """Speeds ramped at 2.5 rad/s^2 of simulated time: on the stamps of a 27 % real-time simulator
    the ramp looks 3.7 x gentler; on simulated time a 3 rad/s^2 limit holds and 2 rad/s^2 fails."""
    t_sim = np.arange(0, 1, 0.008)
    qd = np.zeros((len(t_sim), 6))
    qd[:, 0] = np.clip(t_sim * 2.5, 0, 1.0)
    stamps = t_sim * 3.7
    av, peaks = judge.acceleration_violations(stamps, qd, [2.0] * 6, tol=0.0)
    assert av == [] and peaks[0] < 1.0
    av, peaks = judge.acceleration_violations(stamps, qd, [3.0] * 6, tol=0.0, t_sim=t_sim)
    assert av == [] and peaks[0] == pytest.approx(2.5, rel=0.01)
    av, _ = judge.acceleration_violations(stamps, qd, [2.0] * 6, tol=0.0, t_sim=t_sim)
    assert av and max(tm for tm, _, _ in av) <= 0.4 * 3.7 + 1e-9  # reported on the stamps
