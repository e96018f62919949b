"""Tests of the run analyzer (run_analysis, run_report, scripts/analyze_session.py) on small
synthetic RUN bags written here (synthetic_run.py): success, failures, latency, plots, cameras."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import synthetic_run

from hand_teleop_sessions import run_analysis as ra
from hand_teleop_sessions import session_bag as sb
from hand_teleop_sessions.plan import plan_session
from hand_teleop_sessions.scene import Scene

SCENE = Scene(canister_xy=(0.6, 0.25), place_xy=(0.5, -0.2))
SCRIPTS = os.path.join(os.path.dirname(__file__), '..', '..', 'scripts')


@pytest.fixture(scope='module')
def session():
    return plan_session(SCENE, 2)


@pytest.fixture(scope='module')
def good_bag(session, tmp_path_factory):
    return synthetic_run.write_run_bag(tmp_path_factory.mktemp('run') / 'run.bag', session)


@pytest.fixture(scope='module')
def good(good_bag):
    d = ra.load_run(good_bag)
    return d, ra.analyze(d, ra.RunConfig(place_xy=SCENE.place_xy))


def test_success_on_a_good_run(good, session):
    d, o = good
    assert o['success']
    assert o['lift']['ok'] and o['place']['ok']
    # lifted by lift_height, carried place_drop higher (the carry ends above the release height)
    assert o['lift']['max_height'] == pytest.approx(session.params.lift_height + session.params.place_drop, abs=0.005)
    assert o['lift']['hold_time'] >= session.params.hold_lifted
    assert o['place']['distance'] < 0.01 and o['place']['standing']


def test_tracking_error_reflects_lag(good, session, tmp_path):
    _, o = good
    tr = o['tracking']
    assert tr['n'] > 1000
    assert 0.1 < tr['rms_mm'] < 10.0  # 30 ms lag at up to ~0.25 m/s
    assert tr['max_mm'] >= tr['rms_mm']
    assert tr['rot_rms_deg'] is not None and tr['rot_rms_deg'] < 2.0
    # a lag-free run tracks better than the lagging one: the metric measures the lag
    bag0 = synthetic_run.write_run_bag(tmp_path / 'nolag.bag', session, lag=0.0, cameras=False)
    o0 = ra.analyze(ra.load_run(bag0), ra.RunConfig(place_xy=SCENE.place_xy))
    assert o0['tracking']['rms_mm'] < 0.5 * tr['rms_mm']


def test_latency_by_stamp_match(good):
    _, o = good
    y = o['latency']
    assert y['method'].startswith('stamp match')
    assert y['p50_ms'] == pytest.approx(4.0, abs=0.6)  # synthetic latency 4 ms +- 2 ms
    assert 5.0 < y['p99_ms'] <= 6.1
    assert y['n'] > 3000


def test_latency_from_arrival_stamps(good):
    """arm_node's contract: command stamp = ROS time the hand frame arrived at the node."""
    d, _ = good
    d2 = ra.RunData(hands=d.hands, cmd_temp=[(t, int((t - 0.003) * 1e9), v) for t, _, v in d.cmd_temp])
    lat, method = ra.latencies(d2)
    assert 'arrival' in method
    assert np.median(lat) == pytest.approx(0.003, abs=1e-4)


def test_in_node_latency_from_status_windows():
    """Frame-weighted over the arm nodes' ~status windows; a window without frames does not count."""

    def st(n, p50, p99, mx):
        return {'latency_ms': {'n': n, 'p50': p50, 'p99': p99, 'max': mx} if n else None}

    status = {
        '/reaching_node/status': [(0.1 * i, st(9, 1.0, 2.0, 2.5)) for i in range(99)] + [(10.0, st(0, 0, 0, 0))],
        '/manipulating_node/status': [(11.0, st(1, 30.0, 40.0, 41.0)), (11.1, {'events': {}})],
    }
    y = ra.in_node_latency(ra.RunData(status=status))
    assert y == {'n': 892, 'p50_ms': 1.0, 'p99_ms': 2.0, 'max_ms': 41.0}
    status['/manipulating_node/status'][0] = (11.0, st(100, 30.0, 40.0, 41.0))
    y = ra.in_node_latency(ra.RunData(status=status))
    assert (y['p50_ms'], y['p99_ms']) == (1.0, 40.0)
    assert ra.in_node_latency(ra.RunData()) is None


def test_limits_and_status(good):
    _, o = good
    lim = o['limits']
    assert lim['status_events']['velocity_limit'] == 1
    assert lim['status_events']['clutch_open'] > 10
    assert lim['limit_events'] == 1
    assert lim['gripper_min_z_above_table'] > 0 and not lim['gripper_below_table']
    assert 'cmd_speed_ratio_max' in lim and 'cmd_accel_ratio_max' in lim


def test_modes_and_hand_summary(good, session):
    _, o = good
    assert [m for _, m in o['modes']] == [m for _, m in session.mode_events]
    assert o['hand']['frames'] == len(session.frames)
    assert 100 < o['hand']['rate_hz'] < 120
    assert o['hand']['dropouts'] >= 1


def test_failure_when_the_canister_slips(session, tmp_path):
    bag = synthetic_run.write_run_bag(tmp_path / 'slip.bag', session, slip=True, cameras=False)
    o = ra.analyze(ra.load_run(bag), ra.RunConfig(place_xy=SCENE.place_xy))
    assert not o['success'] and not o['lift']['ok'] and not o['place']['ok']
    assert o['lift']['max_height'] < 0.01


def test_failure_when_placed_off_target(session, tmp_path):
    bag = synthetic_run.write_run_bag(tmp_path / 'off.bag', session, cameras=False, place_error=(0.04, 0.0))
    o = ra.analyze(ra.load_run(bag), ra.RunConfig(place_xy=SCENE.place_xy))
    assert o['lift']['ok'] and not o['place']['ok'] and not o['success']
    assert o['place']['distance'] == pytest.approx(0.04, abs=0.005)


def test_session_bag_alone_gives_na_not_a_crash(tmp_path, session):
    """A bag with only the hand topics (e.g. a user's session): everything robot-side is n/a."""
    p = tmp_path / 'session.bag'
    sb.write_session(p, session, 1_000_000_000)
    o = ra.analyze(ra.load_run(p), ra.RunConfig())
    assert not o['success'] and o['lift']['max_height'] is None and o['tracking']['rms_mm'] is None
    table = ra.outcome_table(o)
    assert 'FAILURE' in table and 'n/a' in table


def test_cli_writes_report(good_bag, tmp_path):
    out = tmp_path / 'report'
    r = subprocess.run(
        [
            sys.executable,
            os.path.join(SCRIPTS, 'analyze_session.py'),
            str(good_bag),
            '--out',
            str(out),
            '--place',
            '0.5',
            '-0.2',
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    for line in (
        'canister lifted',
        'canister placed',
        'tracking error',
        'limit events',
        'hand->command latency',
        'SUCCESS',
    ):
        assert line in r.stdout
    for name in (
        'paths.png',
        'joint_speeds.png',
        'mode_timeline.png',
        'grab_vs_gripper.png',
        'latency_hist.png',
        'canister_height.png',
        'camera_montage.png',
        'camera1.gif',
        'outcome.json',
        'outcome.txt',
    ):
        f = out / name
        assert f.is_file() and f.stat().st_size > 100, name
    from PIL import Image

    with Image.open(out / 'camera_montage.png') as im:
        assert im.size[1] >= 3 * 24  # one row per camera
    with Image.open(out / 'camera1.gif') as im:
        assert im.n_frames >= 2
    summary = json.loads((out / 'outcome.json').read_text())
    assert summary['success'] is True and summary['latency']['p50_ms'] > 0
    # the same run judged against another place target fails, with exit status 1
    r = subprocess.run(
        [
            sys.executable,
            os.path.join(SCRIPTS, 'analyze_session.py'),
            str(good_bag),
            '--out',
            str(tmp_path / 'r2'),
            '--place',
            '0.3',
            '0.3',
            '--no-plots',
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 1 and 'FAILURE' in r.stdout


def test_cli_takes_the_recorded_place_target(good_bag, tmp_path):
    """/sim/place_target in the run bag beats the scene file (which here says elsewhere)."""
    scene = tmp_path / 'scene.yaml'
    scene.write_text('canister_xy: [0.6, 0.25]\nplace_target_xyz: [0.2, 0.4, 0.0575]\n')
    r = subprocess.run(
        [
            sys.executable,
            os.path.join(SCRIPTS, 'analyze_session.py'),
            str(good_bag),
            '--out',
            str(tmp_path / 'r'),
            '--scene',
            str(scene),
            '--no-plots',
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert ra.load_run(good_bag).place_xy == pytest.approx(SCENE.place_xy)


def test_cli_unreadable_bag(tmp_path):
    p = tmp_path / 'junk.bag'
    p.write_bytes(b'not a bag at all')
    r = subprocess.run(
        [sys.executable, os.path.join(SCRIPTS, 'analyze_session.py'), str(p), '--out', str(tmp_path / 'r')],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and 'cannot read' in r.stderr


def test_longest_run_and_mode_at():
    t = np.arange(10) * 0.5
    m = np.array([0, 1, 1, 1, 0, 1, 1, 1, 1, 1], bool)
    assert ra.longest_run(t, m) == pytest.approx(2.0)
    modes = [(1.0, 'a'), (3.0, 'b')]
    assert ra.mode_at(modes, 0.5) == '' and ra.mode_at(modes, 2.0) == 'a' and ra.mode_at(modes, 9) == 'b'


def test_limits_judged_command_to_command(good, session, tmp_path):
    """The good run's commands are within a_max from command to command on their command times;
    one 0.5 rad/s speed step makes the limits row fail and analyze_session exit 3."""
    _, o = good
    lim = o['limits']
    assert lim['command_time_base'] and lim['ok'] and lim['cmd_frames_over'] == 0
    assert 0.5 < lim['cmd_accel_ratio_max'] <= 1.0 + 1e-6
    assert 'limits' in ra.outcome_table(o) and 'PASS' in ra.outcome_table(o).split('limits ')[1][:20]
    bag = synthetic_run.write_run_bag(tmp_path / 'step.bag', session, cameras=False, step_at=3.0)
    o2 = ra.analyze(ra.load_run(bag), ra.RunConfig(place_xy=SCENE.place_xy))
    assert o2['success'] and not o2['limits']['ok']
    assert o2['limits']['cmd_js']['frames_over'] == 1  # onto the step (ramped off)
    assert o2['limits']['cmd_js']['over_by_source'] == {'/rosbag_test': 1}
    r = subprocess.run(
        [
            sys.executable,
            os.path.join(SCRIPTS, 'analyze_session.py'),
            str(bag),
            '--out',
            str(tmp_path / 'r3'),
            '--place',
            '0.5',
            '-0.2',
            '--no-plots',
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 3 and 'LIMITS FAILED' in r.stderr, r.stdout + r.stderr


def test_bag_without_command_times_is_not_judged():
    """Commands all with one time_from_start (older bags: a constant 8 ms) have no command time
    base: the limits row fails rather than judging record times."""
    v = np.zeros(6)
    d = ra.RunData(streams={'/joint_speed_temp': [(1.0, v, 3.0, 'n'), (1.0, v + 0.1, 3.0, 'n')]}, temp_tfs={8_000_000})
    lim = ra.judge_limits(d, (1.0,) * 6, (3.0,) * 6)
    assert not lim['command_time_base'] and not lim['ok']
    assert 'no command time base' in ra.limits_line(lim)


def test_measured_acceleration_on_simulated_time():
    # A 3 rad/s^2 ramp in simulated time; the simulator ran at half real time, so its stamps
    # (wall times the ticks stand for) are twice as far apart: on the stamps the ramp reads 1.5.
    t_sim = np.arange(200) * 0.008
    stamps = 100.0 + 2.0 * t_sim
    qd = np.zeros((200, 6))
    qd[:, 1] = 3.0 * t_sim
    on_sim = ra.measured_acceleration(stamps, qd, [3.0] * 6, t_sim=t_sim)
    on_stamps = ra.measured_acceleration(stamps, qd, [3.0] * 6)
    assert on_sim['ratio_max'] == pytest.approx(1.0, rel=1e-6) and on_sim['over'] == 0
    assert on_stamps['ratio_max'] == pytest.approx(0.5, rel=1e-6)
    assert 100.0 <= on_sim['t_max'] <= stamps[-1]  # reported on the stamps
    # a stop at stamp 101.0 excludes its braking window (on the stamps)
    qd[130:, 1] = 0.0
    braked = ra.measured_acceleration(stamps, qd, [3.0] * 6, stop_times=[stamps[130]], t_sim=t_sim)
    assert braked['over'] == 0
    assert ra.measured_acceleration(stamps, qd, [3.0] * 6, t_sim=t_sim)['over'] > 0
