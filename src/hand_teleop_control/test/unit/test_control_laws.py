"""Algorithms 1-3: pure step functions and the arm/grasp state machines with an ideal robot."""

import dataclasses
import math

import numpy as np
import pytest
from arm_sim import Q0, ArmSim, left_hand

from hand_teleop_control import safety
from hand_teleop_control.control_laws import (
    MANIPULATING,
    REACHING,
    GraspConfig,
    GraspController,
    f_P,
    f_S,
    hand_rotation_change,
    joint_speed,
    manipulating_target,
    reaching_target,
)
from hand_teleop_control.control_params import shipped_arm_config
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as kin

R_CFG = shipped_arm_config(REACHING)
M_CFG = shipped_arm_config(MANIPULATING)


# -- pure functions -------------------------------------------------------------------------------
def test_reaching_target_moves_position_keeps_orientation():
    B = kin.forward(Q0)
    B1 = reaching_target(B, np.array([0.01, -0.02, 0.03]))
    np.testing.assert_allclose(B1[:3, 3] - B[:3, 3], [0.01, -0.02, 0.03], atol=1e-15)
    np.testing.assert_array_equal(B1[:3, :3], B[:3, :3])
    assert B[0, 3] != B1[0, 3]  # input not modified in place


def test_manipulating_target_applies_T_on_the_left():
    B = kin.forward(Q0)
    T = so3.exp([0.0, 0.0, 0.2])
    B1 = manipulating_target(B, np.zeros(3), T)
    np.testing.assert_allclose(B1[:3, :3], T @ B[:3, :3], atol=1e-12)
    np.testing.assert_allclose(B1[:3, 3], B[:3, 3], atol=1e-15)


def test_hand_rotation_change():
    Ha, Hb = so3.exp([0.1, 0.2, 0.3]), so3.exp([0.3, -0.1, 0.2])
    np.testing.assert_allclose(hand_rotation_change(Hb, Ha) @ Ha, Hb, atol=1e-12)


def test_joint_speed_wraps():
    qd = joint_speed([math.pi - 0.01, 0, 0, 0, 0, 0.1], [-math.pi + 0.01, 0, 0, 0, 0, 0.0], 0.008)
    assert qd[0] == pytest.approx(-0.02 / 0.008)
    assert qd[5] == pytest.approx(0.1 / 0.008)


def test_f_P():
    assert f_P(0.0) == 0 and f_P(0.099) == 0 and f_P(0.1) == 0
    assert f_P(1.0) == 255 and f_P(1.3) == 255
    assert f_P(0.55) == round(0.5 * 255)
    vals = [f_P(g / 100) for g in range(101)]
    assert vals == sorted(vals)
    assert f_P(math.nan) == 0
    assert f_P(0.6, c2=0.5, p_max=200) == round(0.2 * 200)


def test_f_S():
    assert f_S(0.0) == 40 and f_S(-1.0) == 40 and f_S(math.nan) == 40
    assert f_S(2.0) == 255 and f_S(100.0) == 255
    vals = [f_S(s / 10) for s in range(50)]
    assert vals == sorted(vals) and min(vals) >= 40 and max(vals) <= 255


def test_grasp_controller_registers():
    g = GraspController(GraspConfig(force=120))
    r = g.registers(0.05, 0.0)
    assert r['rACT'] == 1 and r['rGTO'] == 1 and r['rPRA'] == r['rPRB'] == r['rPRC'] == 0
    assert r['rFRA'] == r['rFRB'] == r['rFRC'] == 120 and r['rSPA'] == 40
    r = g.registers(1.0, 0.1)  # 0.95 in 0.1 s = 9.5 /s -> full speed
    assert r['rPRA'] == 255 and r['rSPA'] == r['rSPB'] == r['rSPC'] == 255
    r = g.registers(0.9, 0.2)  # slow: 1 /s -> mid speed
    assert 40 < r['rSPA'] < 255 and 0 < r['rPRA'] < 255
    assert g.registers(0.9, 0.2) is None  # duplicate stamp
    assert g.registers(math.nan, 0.3) is None
    r = g.registers(0.9, 5.0)  # long gap: no speed from the stale sample
    assert r['rSPA'] == 40
    assert all(0 <= v <= 255 for v in r.values())


def test_config_validation():
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, law='dance')
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, c1=0.8, c1_release=0.9)


def base_to_unity(b):
    """Inverse of the default Unity2Ros mapping base = (z, -x, y)_unity."""
    return np.array([-b[1], b[2], b[0]])


# -- arm controller with an ideal robot -------------------------------------------------------------
def moving_hand(v_unity, grab=1.0, t_stop=None, **kw):
    v = np.asarray(v_unity, float)

    def fn(t):
        tt = t if t_stop is None else min(t, t_stop)
        return left_hand(np.array([0.0, 0.2, 0.0]) + v * tt, grab=grab, stamp=100.0 + t, **kw)

    return fn


@pytest.mark.parametrize('prediction_time', [0.0, R_CFG.prediction_time])
@pytest.mark.parametrize('frame_dt', [0.02, 0.0083, 0.005])
def test_reaching_follows_palm_displacement(frame_dt, prediction_time):
    sim = ArmSim(dataclasses.replace(R_CFG, prediction_time=prediction_time))
    B0 = sim.tool()
    # 8 cm forward, stopping dead: the paper's law lags into the braking; with prediction the
    # arm brakes past the hand (ArmSim's hand is not filtered) and takes ~0.2 s longer to settle
    settle = 0.2 if prediction_time == 0.0 else 0.5
    sim.run(0.8 + settle, moving_hand([0.0, 0.0, 0.1], t_stop=0.8), frame_dt)
    B1 = sim.tool()
    dp = B1[:3, 3] - B0[:3, 3]
    assert dp[0] == pytest.approx(0.08, abs=0.006)  # base_link +x
    assert abs(dp[1]) < 0.003 and abs(dp[2]) < 0.003
    assert so3.angle_between(B0[:3, :3], B1[:3, :3]) < 1e-6  # orientation held
    assert np.all(np.abs(sim.commands[-1][1].velocities) < 1e-9)  # at rest at the end


def test_reaching_scaled_and_up():
    from hand_teleop_control.hand_mapping import UNITY2ROS, HandMapping

    sim = ArmSim(R_CFG, mapping=HandMapping.from_params(UNITY2ROS, 0.5))
    z0 = sim.tool()[2, 3]
    sim.run(1.0, moving_hand([0.0, 0.1, 0.0], t_stop=0.6), 0.01)  # 6 cm up
    assert sim.tool()[2, 3] - z0 == pytest.approx(0.03, abs=0.003)


def test_clutch_open_no_motion_and_reengage_without_jump():
    sim = ArmSim(R_CFG)
    B0 = sim.tool()
    # Open hand (grab 0.5) moving: nothing moves.
    sim.run(0.5, moving_hand([0.0, 0.0, 0.2], grab=0.5), 0.01)
    np.testing.assert_allclose(sim.tool()[:3, 3], B0[:3, 3], atol=1e-12)
    assert all(np.all(c.velocities == 0) for _, c in sim.commands)
    assert all('clutch_open' in c.events for _, c in sim.commands[1:])
    # Close the fist at a far-away hand position (0.1 m ahead): re-anchor, no jump.
    n0 = len(sim.commands)
    sim.run(0.3, lambda t: left_hand([0.0, 0.2, 0.1], grab=1.0, stamp=100 + t), 0.01)
    np.testing.assert_allclose(sim.tool()[:3, 3], B0[:3, 3], atol=1e-12)
    assert all(np.all(c.velocities == 0) for _, c in sim.commands[n0:])
    # Then move 3 cm: exactly that displacement follows.
    t0 = sim.t
    sim.run(0.6, lambda t: left_hand([0.0, 0.2, 0.1 + 0.1 * min(t - t0, 0.3)], stamp=100 + t), 0.01)
    assert sim.tool()[0, 3] - B0[0, 3] == pytest.approx(0.03, abs=0.003)


def test_clutch_hysteresis():
    sim = ArmSim(R_CFG)
    sim.run(0.1, lambda t: left_hand([0, 0.2, 0], grab=0.88, stamp=1 + t))
    assert not sim.ctrl.engaged  # below c1 = 0.9
    sim.run(0.1, lambda t: left_hand([0, 0.2, 0], grab=0.92, stamp=2 + t))
    assert sim.ctrl.engaged
    sim.run(0.1, lambda t: left_hand([0, 0.2, 0], grab=0.87, stamp=3 + t))
    assert sim.ctrl.engaged  # above c1_release = 0.85
    sim.run(0.1, lambda t: left_hand([0, 0.2, 0], grab=0.8, stamp=4 + t))
    assert not sim.ctrl.engaged


def _max_accel(cmds, qd0=np.zeros(6)):
    prev_t, prev = None, qd0
    worst = 0.0
    for t, c in cmds:
        if prev_t is not None and t > prev_t:
            worst = max(worst, float(np.max(np.abs(c.velocities - prev) / max(t - prev_t, 1e-4))))
        prev_t, prev = t, c.velocities
    return worst


def test_stale_hand_decelerates_to_rest_within_accel_limit():
    sim = ArmSim(R_CFG)
    sim.run(0.5, moving_hand([0.0, 0.0, 0.25]), 0.01)
    assert np.max(np.abs(sim.qd)) > 0.1
    n0 = len(sim.commands)
    sim.run(0.6, lambda t: 'skip', 0.01)  # frames stop arriving
    tail = sim.commands[n0:]
    assert any('stale_hand' in c.events for _, c in tail)
    assert np.all(tail[-1][1].velocities == 0)
    a = np.array(R_CFG.limits.a_max)
    for (t0, c0), (t1, c1) in zip(sim.commands[n0 - 1 :], tail):
        assert np.all(np.abs(c1.velocities - c0.velocities) <= a * (t1 - t0) + 1e-9)
    # ... and it stops within hand_timeout + (speed / a_max) + one cycle.
    t_zero = next(t for t, c in tail if np.all(c.velocities == 0))
    assert t_zero - tail[0][0] < R_CFG.hand_timeout + 1.0 + 0.02


def test_hand_lost_decelerates():
    sim = ArmSim(R_CFG)
    sim.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    n0 = len(sim.commands)
    sim.run(0.8, lambda t: None, 0.01)
    tail = sim.commands[n0:]
    assert all('hand_lost' in c.events for _, c in tail)
    speeds = [np.max(np.abs(c.velocities)) for _, c in tail]
    assert speeds == sorted(speeds, reverse=True) and speeds[-1] == 0.0


def test_invalid_hand_decelerates_and_is_reported():
    sim = ArmSim(R_CFG)
    sim.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    n0 = len(sim.commands)
    sim.run(0.8, lambda t: left_hand([math.nan, 0, 0], stamp=200 + t), 0.01)
    tail = sim.commands[n0:]
    assert all('invalid_hand' in c.events for _, c in tail)
    assert np.all(tail[-1][1].velocities == 0)
    assert all(np.all(np.isfinite(c.velocities)) for _, c in sim.commands)
    assert sim.ctrl.counters.get('invalid_hand', 0) > 0


def test_stale_joint_states_brake_to_rest_within_the_limit():
    sim = ArmSim(R_CFG)
    sim.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    assert np.max(np.abs(sim.qd)) > 0.1
    sim.joint_states_fresh = False
    n0 = len(sim.commands)
    sim.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    tail = sim.commands[n0 - 1 :]
    assert len(tail) > 2 and all('stale_joint_states' in c.events for _, c in tail[1:])
    a_dt = np.asarray(R_CFG.limits.a_max) * R_CFG.dt + 1e-12
    for (_, c0), (_, c1) in zip(tail, tail[1:]):
        assert np.all(np.abs(c1.velocities - c0.velocities) <= a_dt)
        assert np.max(np.abs(c1.velocities)) <= np.max(np.abs(c0.velocities)) + 1e-12
    assert np.all(tail[-1][1].velocities == 0)


def test_mode_gating_and_handover():
    sim = ArmSim(R_CFG, mode=MANIPULATING)
    sim.run(0.3, moving_hand([0.0, 0.0, 0.25]), 0.01)
    assert not sim.commands and sim.silent_steps > 0  # other arm mode: publishes nothing
    # Hand-over: the node becomes active while the arm moves at 0.3 rad/s; the first command starts
    # from that measured speed (no jump to zero or to a new speed).
    sim.mode = REACHING
    sim.qd = np.array([0.3, 0, 0, 0, 0, 0])
    sim.run(0.02, moving_hand([0.0, 0.0, 0.0], grab=0.0), 0.01)
    first = sim.commands[0][1].velocities
    assert abs(first[0] - 0.3) <= R_CFG.limits.a_max[0] * R_CFG.dt + 1e-9
    assert _max_accel(sim.commands, np.array([0.3, 0, 0, 0, 0, 0])) <= max(R_CFG.limits.a_max) + 1e-6


def test_mode_off_ramps_down_then_silent():
    sim = ArmSim(R_CFG)
    sim.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    moving = np.max(np.abs(sim.qd))
    assert moving > 0.1
    sim.mode = 'idle'
    n0 = len(sim.commands)
    sim.run(1.0, moving_hand([0.0, 0.0, 0.25], t_stop=None), 0.01)
    tail = sim.commands[n0:]
    assert tail and all('mode_off' in c.events for _, c in tail)
    assert np.all(tail[-1][1].velocities == 0)
    assert sim.silent_steps > 10 and not sim.ctrl.active
    # Switching straight to the other arm mode: silent at once.
    sim2 = ArmSim(R_CFG)
    sim2.run(0.4, moving_hand([0.0, 0.0, 0.25]), 0.01)
    sim2.mode = MANIPULATING
    n0 = len(sim2.commands)
    sim2.run(0.2, moving_hand([0.0, 0.0, 0.25]), 0.01)
    assert len(sim2.commands) == n0


def test_velocity_limit_scales_whole_vector():
    cfg = dataclasses.replace(
        R_CFG, limits=safety.Limits(qd_max=(0.2,) * 6, a_max=(50.0,) * 6, w_stop=0.002, w_slow=0.01)
    )
    sim = ArmSim(cfg)
    sim.run(0.5, moving_hand([0.0, 0.0, 1.0]), 0.01)  # 1 m/s hand
    speeds = [np.max(np.abs(c.velocities)) for _, c in sim.commands]
    assert max(speeds) <= 0.2 + 1e-9
    assert any('velocity_limit' in c.events for _, c in sim.commands)


def test_workspace_floor_never_crossed():
    cfg = dataclasses.replace(
        R_CFG, workspace=safety.WorkspaceBox(-0.9, 0.9, -0.9, 0.9, 0.3, 1.0), tcp_offset=(0.0, 0.0, 0.0)
    )
    sim = ArmSim(cfg)
    assert sim.tool()[2, 3] > 0.3
    sim.run(1.5, moving_hand([0.0, -0.2, 0.0]), 0.01)  # hand down 0.3 m
    zs = [kin.forward(c.positions)[2, 3] for _, c in sim.commands]
    assert min(zs) >= 0.3 - 1e-3
    assert sim.tool()[2, 3] >= 0.3 - 2e-3
    assert any('workspace' in c.events for _, c in sim.commands)


def test_hand_jump_ignored():
    sim = ArmSim(R_CFG)
    B0 = sim.tool()
    sim.run(0.2, lambda t: left_hand([0, 0.2, 0.0 if t < 0.1 else 0.2], stamp=1 + t), 0.01)  # 20 cm jump
    np.testing.assert_allclose(sim.tool()[:3, 3], B0[:3, 3], atol=1e-9)
    assert sim.ctrl.counters.get('hand_jump', 0) == 1


def test_unreachable_target_stops():
    # Tool near full stretch: moving further out has no IK solution -> decelerate, report.
    q = np.array([0.0, -0.3, 0.05, -1.57, -1.57, 0.0])
    cfg = dataclasses.replace(R_CFG, workspace=safety.WorkspaceBox(-2, 2, -2, 2, -2, 2))
    sim = ArmSim(cfg, q0=q)
    out = kin.forward(q)[:3, 3].copy()
    out[2] = 0.0
    out /= np.linalg.norm(out)  # base_link, horizontal, from the base towards the tool
    sim.run(1.0, moving_hand(0.3 * base_to_unity(out)), 0.01)
    evs = set(e for _, c in sim.commands for e in c.events)
    assert any(e.startswith('ik_') for e in evs) or 'singularity' in evs, evs
    reach = np.linalg.norm(sim.tool()[:2, 3])
    assert reach < 0.95  # stopped before the arm's 0.95 m horizontal reach
    assert all(np.all(np.isfinite(c.velocities)) for _, c in sim.commands)


def test_manipulating_follows_rotation_and_position():
    sim = ArmSim(M_CFG)
    B0 = sim.tool()

    def fn(t):
        tt = min(t, 0.5)
        a = 0.8 * tt  # 0.4 rad about Unity +y (up)
        n = (0.0, -1.0, 0.0)
        d = (math.sin(a), 0.0, math.cos(a))
        return left_hand([0.05 * tt, 0.2, 0.0], grab=0.0, normal=n, direction=d, stamp=1 + t)

    sim.run(0.9, fn, 0.011)
    B1 = sim.tool()
    rv = so3.log(B1[:3, :3] @ B0[:3, :3].T)  # base_link rotation of the tool
    # Unity +y = base_link +z; Unity's rotation from +z towards +x is about Unity +y in a left-handed
    # frame... computed: direction (sin a, 0, cos a) maps to (cos a, -sin a, 0): about base -z.
    np.testing.assert_allclose(rv, [0.0, 0.0, -0.4], atol=0.02)
    dp = B1[:3, 3] - B0[:3, 3]
    np.testing.assert_allclose(dp, [0.0, -0.025, 0.0], atol=0.003)  # Unity +x = base_link -y


def test_manipulating_moves_with_open_hand_reaching_does_not():
    for cfg, should_move in ((M_CFG, True), (R_CFG, False)):
        sim = ArmSim(cfg)
        x0 = sim.tool()[0, 3]
        sim.run(0.6, moving_hand([0.0, 0.0, 0.1], grab=0.0, t_stop=0.4), 0.01)
        moved = sim.tool()[0, 3] - x0
        assert (abs(moved - 0.04) < 0.005) if should_move else (abs(moved) < 1e-12)


def test_singularity_slowdown_towards_wrist_singularity():
    # q5 close to 0 is the wrist singularity; rotating the hand to drive q5 towards 0 must slow down.
    q = np.array([0.0, -1.9, 1.9, -1.57, -0.08, 0.0])
    w0 = kin.manipulability(q)
    assert w0 < M_CFG.limits.w_slow
    # Try a range of hand rotations; any motion that lowers manipulability must be scaled.
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]):
        s = ArmSim(M_CFG, q0=q)

        def fn(t, ax=np.array(axis, float)):
            R = so3.exp(ax * 0.6 * min(t, 0.5))
            n = R @ np.array([0.0, -1.0, 0.0])
            d = R @ np.array([0.0, 0.0, 1.0])
            return left_hand([0, 0.2, 0], grab=0.0, normal=n, direction=d, stamp=1 + t)

        s.run(0.6, fn, 0.01)
        ws = [kin.manipulability(c.positions) for _, c in s.commands]
        assert min(ws) >= 0.0
        if any('singularity' in c.events for _, c in s.commands):
            return
    pytest.fail('no hand rotation triggered the singularity slow-down')
