"""Real-time stepping loop (fake clock: rate, catch-up, dropping, RTF) and the node's parameter
files (every key declared, valid and commented)."""

import os

import pytest

from hand_teleop_common.params import ParamError, load_yaml, validate
from hand_teleop_description.scene_params import SCENE_PARAMS
from ur5_sim.realtime_loop import RealTimeLoop
from ur5_sim.sim_params import SIM_PARAMS, cell_config

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', 'config')
SCENE_CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'hand_teleop_description', 'config')


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def make_loop(tick_cost=0.0, stall_at=None, stall=0.0, max_lag=0.05):
    clock = FakeClock()
    ticks = []

    def tick():
        ticks.append(clock.t)
        clock.t += tick_cost
        if stall_at is not None and len(ticks) == stall_at:
            clock.t += stall

    def idle(timeout):
        clock.t += timeout  # sleeps exactly until the deadline

    return RealTimeLoop(0.002, tick, idle, max_lag=max_lag, clock=clock), clock, ticks


def test_loop_keeps_wall_clock_rate_and_reports_rtf():
    loop, clock, ticks = make_loop(tick_cost=0.0004)
    reports = []
    loop.run(lambda: clock.t >= 2.0, report_every=0.5, on_report=lambda l: reports.append((l.rtf, l.busy_fraction)))
    assert len(ticks) == pytest.approx(1000, abs=2)
    assert reports and all(r[0] == pytest.approx(1.0, abs=0.01) for r in reports)
    assert reports[-1][1] == pytest.approx(0.2, abs=0.01)


def test_loop_catches_up_after_short_stall():
    loop, clock, ticks = make_loop(stall_at=100, stall=0.03, max_lag=0.05)
    loop.run(lambda: clock.t >= 1.0)
    assert loop.dropped_ticks == 0
    assert len(ticks) == pytest.approx(500, abs=2)


def test_loop_drops_backlog_after_long_stall():
    loop, clock, ticks = make_loop(stall_at=100, stall=0.2, max_lag=0.05)
    loop.run(lambda: clock.t >= 1.0)
    assert loop.dropped_ticks >= 90
    assert len(ticks) < 420


def test_loop_overloaded_rtf_below_one():
    loop, clock, ticks = make_loop(tick_cost=0.004, max_lag=0.01)
    reports = []
    loop.run(lambda: clock.t >= 2.0, report_every=0.5, on_report=lambda l: reports.append(l.rtf))
    assert reports[-1] == pytest.approx(0.5, abs=0.02)


def _commented(path):
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s or s.startswith('#'):
                continue
            assert '#' in s, '%s: key without a comment: %s' % (path, s)


@pytest.mark.parametrize(
    'path, specs',
    [(os.path.join(CONFIG, 'sim.yaml'), SIM_PARAMS), (os.path.join(SCENE_CONFIG, 'scene.yaml'), SCENE_PARAMS)],
)
def test_config_files_valid_and_commented(path, specs):
    raw = load_yaml(path)
    assert set(raw) == {p.name for p in specs}  # every declared key present
    validate(specs, raw)
    _commented(path)


def test_scene_defaults_match_paper_q0():
    p = validate(SCENE_PARAMS + SIM_PARAMS, {})
    assert tuple(p.q0) == (-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324)
    assert cell_config(p).physics_rate == 500.0


@pytest.mark.parametrize(
    'key, value',
    [
        ('physics_rate', 600.0),
        ('physics_rate', 250.0),
        ('realtime_port', 70000),
        ('camera_rate', 0.0),
        ('q0', [0, 0, 0]),
        ('canister_xy', [float('nan'), 0.0]),
        ('cameras_enabled', 'yes'),
        ('bogus_key', 1),
    ],
)
def test_bad_parameters_are_rejected_by_name(key, value):
    with pytest.raises(ParamError, match=key):
        validate(SIM_PARAMS + SCENE_PARAMS, {key: value})
