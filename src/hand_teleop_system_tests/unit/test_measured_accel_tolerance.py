"""Where run_analysis.MEASURED_ACCEL_TOL comes from: ur5_sim's joint controller ramps its speed
target at exactly the speedj `a`; the pybullet joint motors tracking that target overshoot at the
ramp corners. Speed steps at a = a_max in the cell (no ROS), the measured speed sampled like the
ground truth (50 Hz shipped, 125 Hz in the system tests) and differenced as the analyzer does."""

import numpy as np
import pytest

pytest.importorskip('pybullet')
from hand_teleop_sessions import run_analysis as ra  # noqa: E402
from ur5_sim.cell import CellConfig, SimCell  # noqa: E402

A = 3.0
STEPS = (
    [0, 0.35, 0, 0, 0, 0],
    [0, -0.35, 0, 0, 0, 0],
    [0.3, 0.3, -0.4, 0.5, 0.5, 0.5],
    [0] * 6,
    [0, 0, 0.8, 0, 0, 0],
    [0, 0, -0.8, 0, 0, 0],
    [0] * 6,
    [0.2, -0.2, 0.3, -0.6, 0.6, 1.0],
    [0] * 6,
)


@pytest.fixture(scope='module')
def profile():
    cell = SimCell(CellConfig())
    measured, target = [], []
    for goal in [[0] * 6] + list(STEPS):
        cell.ctrl.speed(np.array(goal, float), A)
        for _ in range(int(0.6 / cell.dt)):
            q, qd, _ = cell.ctrl.step(cell.dt)
            cell.world.set_arm_targets(q, qd)
            cell.world.step()
            measured.append(cell.world.arm_state()[1].copy())
            target.append(qd.copy())
    return np.arange(len(measured)) * cell.dt, np.array(measured), np.array(target)


@pytest.mark.parametrize('every', [10, 4])  # 500 Hz ticks: 50 Hz and 125 Hz truth
def test_measured_overshoot_is_inside_the_tolerance(profile, every):
    t, measured, target = profile
    _, acc_t = ra.difference_over(t[::every], target[::every], ra.ACCEL_SPAN)
    _, acc_m = ra.difference_over(t[::every], measured[::every], ra.ACCEL_SPAN)
    assert np.max(np.abs(acc_t)) <= A * (1 + 1e-9)  # the target ramps at exactly a
    peak = np.max(np.abs(acc_m)) / A
    assert 1.0 < peak < 1.0 + ra.MEASURED_ACCEL_TOL / 3  # ~1.025: a third of the tolerance
    m = ra.measured_acceleration(t[::every], measured[::every], (A,) * 6)
    assert m['over'] == 0 and m['ratio_max'] == pytest.approx(peak)
