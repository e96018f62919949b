"""Tests of the hand-session planner (hand_teleop_sessions: plan, synthesis, ideal_replay, verify,
closed_loop): determinism, scene awareness, human-like motion, clutch strokes, drop-outs, gestures
and the mapping inverse."""

import numpy as np
import pytest

from hand_teleop_control.control_laws import MANIPULATING, REACHING
from hand_teleop_control.hand_mapping import UNITY_SWAP_YZ, HandMapping
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions.cell_geometry import grasp_rotation, gripper_clearance, path_clear
from hand_teleop_sessions.closed_loop import load_control_configs, replay_control_laws
from hand_teleop_sessions.ideal_replay import replay_ideal
from hand_teleop_sessions.inverse_mapping import unity_delta_from_base, unity_rotation_from_base
from hand_teleop_sessions.min_jerk import min_jerk, min_jerk_rate
from hand_teleop_sessions.plan import plan_session
from hand_teleop_sessions.plan_params import PlanParams
from hand_teleop_sessions.scene import Scene, load_scene
from hand_teleop_sessions.session import Session, first_index, map_sample
from hand_teleop_sessions.synthesis import segment_at
from hand_teleop_sessions.verify import classify_gestures, verify

SCENE = Scene()  # the simulator's default scene
OTHER = Scene(canister_xy=(0.55, -0.22), place_xy=(0.62, 0.18))


@pytest.fixture(scope='module')
def ref():
    return plan_session(SCENE, 1)


@pytest.fixture(scope='module')
def other():
    return plan_session(OTHER, 7)


def palm(session, side=None):
    side = side or session.params.arm_hand
    return np.array([f.hand(side).palm_center for f in session.frames])


def present(session, side=None):
    side = side or session.params.arm_hand
    return np.array([f.hand(side).is_present for f in session.frames])


def phases(session):
    return [h.phase for h in session.arm()]


def smooth_speed(session, window=0.05):
    """Palm speed over ~window s (noise averaged out), present frames only."""
    t = session.times()
    p = palm(session)
    ok = present(session)
    k = max(1, int(round(window * session.params.rate_hz)))
    v = np.linalg.norm(p[k:] - p[:-k], axis=1) / (t[k:] - t[:-k])
    both = ok[k:] & ok[:-k]
    return v[both], np.array(phases(session))[:-k][both]


# ---- determinism ----------------------------------------------------------------------------
def test_same_seed_same_session(ref):
    again = plan_session(SCENE, 1)
    assert len(again.frames) == len(ref.frames)
    assert again.mode_events == ref.mode_events
    np.testing.assert_array_equal(palm(again), palm(ref))
    np.testing.assert_array_equal(again.times(), ref.times())
    assert [f.left.grab_strength for f in again.frames] == [f.left.grab_strength for f in ref.frames]


def test_different_seed_differs(ref):
    s2 = plan_session(SCENE, 2)
    n = min(len(s2.frames), len(ref.frames))
    assert not np.allclose(palm(s2)[:n], palm(ref)[:n])
    # the planned grasp is the same scene, but the approach yaw is drawn per seed
    assert np.allclose(s2.targets['start'], ref.targets['start'])


def test_scene_changes_targets(ref, other):
    g1, g2 = ref.targets['grasp'], other.targets['grasp']
    assert np.linalg.norm(g1[:3, 3] - g2[:3, 3]) > 0.1
    for s in (ref, other):
        # canister axis at grasp_offset along tool0 z, at the grasp height above the table
        axis = s.targets['grasp'][:3, 3] + s.params.grasp_offset * s.targets['grasp'][:3, 2]
        np.testing.assert_allclose(axis[:2], s.scene.canister_xy, atol=1e-9)
        assert axis[2] == pytest.approx(s.scene.table_top_z + s.params.grasp_height)
        placed = (
            s.targets["placed"][:3, 3]
            + s.params.held_offset * s.targets["placed"][:3, 2]
            + s.params.held_lateral * s.targets["placed"][:3, 0]
        )
        np.testing.assert_allclose(placed[:2], s.scene.place_xy, atol=1e-9)


@pytest.mark.parametrize(
    'scene,seed', [(SCENE, 1), (OTHER, 7), (Scene(canister_xy=(0.7, -0.15), place_xy=(0.5, 0.2)), 2)]
)
def test_plan_verifies_in_several_scenes(scene, seed):
    """Ideal replay reaches the grasp, IK exists all along, classifier agrees with /system_mode."""
    s = plan_session(scene, seed)
    assert verify(s) == []


def test_verify_flags_a_canister_in_the_grippers_way():
    """A canister inside the open gripper's sweep at Q0 cannot be reached without pushing it."""
    s = plan_session(Scene(canister_xy=(0.62, 0.0)), 2)
    assert any('open gripper' in p and 'canister' in p for p in verify(s, closed_loop=False))


def test_reaching_route_and_standoff_keep_clear(ref, other):
    for s in (ref, other):
        route = s.targets['reach_route']
        assert path_clear(s.targets['start'][:3, :3], list(route), s.scene)
        rr = replay_ideal(s)
        i = first_index(s, 'approach')
        assert min(gripper_clearance(T, s.scene) for T in rr.poses[:i]) > 0.01


def test_verify_detects_a_wrong_plan(ref):
    """verify() can fail: replaying the plan from a different start pose misses the grasp."""
    wrong = Session(
        ref.frames,
        ref.mode_events,
        ref.segments,
        ref.gesture_windows,
        dict(ref.targets, grasp=ref.targets['grasp'] @ _shift(0.02)),
        ref.mapping,
        ref.scene,
        ref.params,
        ref.seed,
        ref.duration,
    )
    probs = verify(wrong)
    assert any('grasp position error' in p for p in probs)


def _shift(dz):
    T = np.eye(4)
    T[2, 3] = dz
    return T


# ---- timing and human-like motion -------------------------------------------------------------
def test_frame_rate_and_jitter(ref):
    dt = np.diff(ref.times())
    assert 100.0 <= 1.0 / dt.mean() <= 120.0
    assert dt.min() >= 1 / 125.0 - 1e-9 and dt.max() <= 1 / 95.0 + 1e-9
    assert dt.std() > 1e-4  # uneven like a real Leap, not a perfect clock
    fps = np.array([f.fps for f in ref.frames])
    assert 95 < fps.min() and fps.max() < 125


def test_speeds_human_like(ref):
    v, ph = smooth_speed(ref)
    assert v.max() < 0.6  # m/s, no superhuman jumps
    reach = v[np.char.startswith(ph.astype(str), 'reach_')]
    assert 0.1 < reach.max() < 0.35
    approach = v[ph == 'approach']
    assert approach.max() < 0.12  # fine approach is slow (0.08 m/s peak + tremor)


def test_minimum_jerk_profile():
    s = np.linspace(0, 1, 101)
    m = np.array([min_jerk(x) for x in s])
    assert m[0] == 0 and m[-1] == pytest.approx(1) and m[50] == pytest.approx(0.5)
    assert np.all(np.diff(m) >= 0)
    assert min_jerk_rate(0.5) == pytest.approx(1.875)
    assert min_jerk_rate(0.0) == 0.0 and min_jerk_rate(1.0) == 0.0


def test_tremor_and_noise_sub_mm(ref):
    """During the lifted hold the palm is still: residual is tremor + noise, sub-mm, 8-12 Hz."""
    ph = np.array(phases(ref))
    idx = np.where((ph == 'hold_lifted') & present(ref))[0]
    p = palm(ref)[idx]
    t = ref.times()[idx]
    r = p - p.mean(axis=0)
    std = np.linalg.norm(r.std(axis=0))
    assert 0.00005 < std < 0.001
    assert np.abs(r).max() < 0.002
    # dominant frequency of the residual (resampled uniformly) lies in the tremor band
    tu = np.arange(t[0], t[-1], 0.005)
    x = np.interp(tu, t, r[:, 0])
    power = np.abs(np.fft.rfft(x - x.mean())) ** 2
    f = np.fft.rfftfreq(len(x), 0.005)
    band = (f > 7.5) & (f < 12.5)
    rest = (f > 1.0) & ~band
    assert power[band].mean() > 5.0 * power[rest].mean()  # tremor peak above the white noise


# ---- clutch, drop-outs, grab strength ---------------------------------------------------------
def test_reaching_uses_clutch_strokes(ref):
    """EE displacement = sum of palm displacements while the fist is closed; the relaxed hand moves
    back between strokes (re-anchoring), so the palm travels much more than its net displacement."""
    rr = replay_ideal(ref)
    i_pre = first_index(ref, 'gesture_manipulating')
    ee_pre = rr.poses[i_pre][:3, 3]
    np.testing.assert_allclose(ee_pre, ref.targets['pre_grasp'][:3, 3], atol=0.003)
    engages = np.sum(rr.clutched[1:] & ~rr.clutched[:-1])
    assert engages >= ref.params.min_strokes
    # palm moves while not clutched in reaching (re-anchoring)
    ph = phases(ref)
    rean = [i for i, p in enumerate(ph) if p.startswith('reanchor_')]
    assert rean, 'no re-anchoring stroke'
    p = palm(ref)
    assert np.linalg.norm(p[rean[-1]] - p[rean[0]]) > 0.03
    assert not rr.clutched[rean].any()
    arm = ref.arm()
    assert all(arm[i].grab_strength < 0.85 for i in rean if arm[i].is_present)


def test_grab_strength_per_phase(ref):
    arm = ref.arm()
    segs_driving = [s for s in ref.segments if s.phase.startswith('reach_') and s.driving]
    for s in segs_driving:
        g = [h.grab_strength for f, h in zip(ref.frames, arm) if s.t0 <= f.t < s.t0 + s.dur and h.is_present]
        assert g and min(g) >= 0.9  # fist = clutch closed all through a stroke
    for phase, lo, hi in (
        ('approach', 0.0, 0.1),
        ('wrist_rotate', 0.0, 0.1),
        ('hold_lifted', 0.9, 1.0),
        ('carry', 0.9, 1.0),
        ('retreat', 0.0, 0.1),
    ):
        g = [h.grab_strength for h in arm if h.phase == phase and h.is_present]
        assert g and lo <= min(g) and max(g) <= hi, phase


def test_dropouts_present_and_harmless(ref):
    ok = present(ref)
    ph = phases(ref)
    t = ref.times()
    withdrawn = np.array([p == 'withdrawn' for p in ph])
    gaps = []
    start = None
    for i in range(len(ok)):
        if not ok[i] and not withdrawn[i] and start is None:
            start = i
        if ok[i] and start is not None:
            gaps.append((start, i))
            start = None
    assert 1 <= len(gaps) <= ref.params.n_dropouts
    for a, b in gaps:
        assert 0.04 <= t[b] - t[a] <= 0.32
        # never while the hand drives the arm (the control nodes re-anchor after a drop-out)
        for i in range(a, b):
            seg = ref.segments[segment_at(ref.segments, t[i])]
            assert not seg.driving and 'fist' not in (seg.a.shape, seg.b.shape)
        assert ref.arm()[b].hand_id != ref.arm()[a - 1].hand_id  # reacquired hand: new id
        assert ref.arm()[b].time_visible < 0.02
    assert withdrawn.any() and not ok[withdrawn].any()


def test_palm_vectors_valid_for_the_mapping(ref):
    """Every present hand passes hand_mapping's validation (unit, perpendicular)."""
    for f in ref.frames:
        for side in ('left', 'right'):
            h = f.hand(side)
            if h.is_present:
                map_sample(h, side, ref.mapping)


# ---- gestures and modes -------------------------------------------------------------------------
def test_mode_events_and_classifier_agree(ref):
    modes = [m for _, m in ref.mode_events]
    assert modes == [REACHING, MANIPULATING]
    cls = classify_gestures(ref)
    assert [m for _, m in cls] == modes
    for (t1, _), (t2, _) in zip(cls, ref.mode_events):
        assert abs(t1 - t2) < 0.3


def test_gesture_hand_only_present_for_gestures(ref):
    g = present(ref, ref.params.gesture_hand)
    t = ref.times()
    assert 0.05 < g.mean() < 0.3
    for t_in, t_out, _ in ref.gesture_windows:
        inside = (t >= t_in) & (t < t_out)
        assert g[inside].all()
    # arm hand still while the gesture hand gestures before reaching
    w = ref.gesture_windows[0]
    inside = (t >= w[0]) & (t < w[1]) & present(ref)
    p = palm(ref)[inside]
    assert np.ptp(p, axis=0).max() < 0.003


def test_single_hand_sessions_verify():
    for side in ('left', 'right'):
        s = plan_session(SCENE, 4, params=PlanParams(arm_hand=side, gesture_hand=side))
        assert verify(s) == [], side
        other = 'left' if side == 'right' else 'right'
        assert not present(s, other).any()


# ---- mapping inverse ----------------------------------------------------------------------------
def test_inverse_mapping_roundtrip():
    m = HandMapping.from_params(UNITY_SWAP_YZ, 1.7)
    d = np.array([0.1, -0.2, 0.05])
    du = unity_delta_from_base(m, d)
    np.testing.assert_allclose(m.scale * (m.unity_to_base @ du), d)
    R = grasp_rotation(0.3) @ kin.forward(SCENE.q0)[:3, :3].T
    Ru = unity_rotation_from_base(m, R)
    v = np.array([0.0, -1.0, 0.0])
    np.testing.assert_allclose(m.unity_to_base @ (Ru @ v), R @ (m.unity_to_base @ v), atol=1e-12)
    assert np.linalg.det(Ru) == pytest.approx(1.0)


def test_other_mapping_still_reaches_the_grasp(ref):
    m = HandMapping.from_params(UNITY_SWAP_YZ, 1.5)
    s = plan_session(SCENE, 1, mapping=m)
    assert verify(s) == []
    # the hand motion itself differs (expressed through another mapping)
    n = min(len(s.frames), len(ref.frames))
    assert not np.allclose(palm(s)[:n], palm(ref)[:n], atol=0.01)


def test_scene_from_sim_yaml(tmp_path):
    p = tmp_path / 'scene.yaml'
    p.write_text(
        'table_height: 0.75\nq0: [0, -1.5, 1.5, -1.5, -1.5, 0]\ncanister_xy: [0.5, 0.1]\n'
        'canister_height: 0.12\nplace_target_xyz: [0.4, -0.3, 0.06]\n'
    )
    s = load_scene(p)
    assert s.canister_xy == (0.5, 0.1) and s.place_xy == (0.4, -0.3)
    assert s.table_top_z == 0.0 and s.canister_height == 0.12 and s.q0[1] == -1.5
    p.write_text('q0: [0, 1]\n')
    with pytest.raises(ValueError, match='q0'):
        load_scene(p)


# ---- the project's control laws -----------------------------------------------------------------
def test_control_laws_execute_the_plan(ref):
    """The real ArmControllers (filters, clutch hysteresis, limits) on an ideal arm reach the grasp."""
    cl = replay_control_laws(ref)
    i = first_index(ref, 'grasp')
    j = int(np.searchsorted(cl.times, ref.frames[i].t))
    err = np.linalg.norm(cl.poses[j][:3, 3] - ref.targets['grasp'][:3, 3])
    assert err < 0.008
    assert cl.events.get('clutch_open', 0) > 0  # the clutch really opened between strokes
    assert not any(k.startswith('ik_') for k in cl.events)


def test_closed_loop_check_can_fail(ref):
    """A controller far slower than the plan loses the hand motion: verify() says so."""
    import dataclasses

    configs = load_control_configs()
    slow = {}
    for law, (cfg, mapping, filt, side) in configs.items():
        lim = dataclasses.replace(cfg.limits, qd_max=(0.05,) * 6)
        slow[law] = (dataclasses.replace(cfg, limits=lim), mapping, filt, side)
    probs = verify(ref, configs=slow)
    assert any('control laws miss the grasp' in p for p in probs)
