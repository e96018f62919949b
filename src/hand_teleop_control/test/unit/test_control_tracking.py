"""Closing the loop on the measured pose (control_laws.ArmController): limited cycles and an arm
that does not execute its commands must not lose hand displacement; the reference stays on its
leash. The arm is test/unit/arm_sim.ArmSim with a configurable execution shortfall."""

import dataclasses

import numpy as np
import pytest
from arm_sim import ArmSim, left_hand

from hand_teleop_control import safety
from hand_teleop_control.control_laws import MANIPULATING, REACHING
from hand_teleop_control.control_params import shipped_arm_config

R_CFG = shipped_arm_config(REACHING)


class SlowArm(ArmSim):
    """Executes `fraction` of every commanded joint speed (a simulator below real time, a
    controller dropping commands); fraction 0 = an arm that does not move at all."""

    def __init__(self, cfg, fraction, **kw):
        super().__init__(cfg, **kw)
        self.fraction = fraction

    def _advance(self, t):
        self.q = self.q + self.fraction * self.qd * (t - self.t)
        self.t = t


def stroke(v_unity, t_stop, grab=1.0):
    """Palm moving at v_unity (m/s, Unity) until t_stop, then held still (min-jerk-free, harsh)."""
    v = np.asarray(v_unity, float)

    def fn(t):
        tt = min(t, t_stop)
        return left_hand(np.array([0.0, 0.2, 0.0]) + v * tt, grab=grab, stamp=100.0 + t)

    return fn


def travel(sim, duration, fn, axis=0):
    x0 = sim.tool()[axis, 3]
    sim.run(duration, fn, 0.009)
    return sim.tool()[axis, 3] - x0


IDEAL_6CM = None


def ideal_6cm():
    """x travel of the ideal arm for the 6 cm stroke (the first frame only anchors: a bit less)."""
    global IDEAL_6CM
    if IDEAL_6CM is None:
        IDEAL_6CM = travel(ArmSim(R_CFG), 1.6, stroke([0.0, 0.0, 0.1], 0.6))
        assert IDEAL_6CM == pytest.approx(0.06, abs=0.003)
    return IDEAL_6CM


@pytest.mark.parametrize('fraction', [0.7, 0.85])
def test_execution_shortfall_is_made_up(fraction):
    # 6 cm forward (base_link +x) at 0.1 m/s; the arm executes only `fraction` of each command.
    assert travel(SlowArm(R_CFG, fraction), 1.6, stroke([0.0, 0.0, 0.1], 0.6)) == pytest.approx(ideal_6cm(), abs=0.001)
    # The same arm with the correction off loses about (1 - fraction) of the stroke (the old law).
    cfg = dataclasses.replace(R_CFG, tracking_gain=0.0)
    assert travel(SlowArm(cfg, fraction), 1.6, stroke([0.0, 0.0, 0.1], 0.6)) < ideal_6cm() * (
        1.0 - 0.5 * (1.0 - fraction)
    )


def test_velocity_limited_cycles_keep_the_displacement():
    # The hand is faster than the joint speed limit allows: the limiter scales the commands down;
    # the part it holds back stays pending, so the arm still ends where the hand put it.
    cfg = dataclasses.replace(
        R_CFG, limits=safety.Limits(qd_max=(0.15,) * 6, a_max=(3.0,) * 6, w_stop=0.002, w_slow=0.01)
    )
    sim = ArmSim(cfg)
    d = travel(sim, 2.0, stroke([0.0, 0.0, 0.1], 0.4))  # 4 cm at 0.1 m/s
    assert any('velocity_limit' in c.events for _, c in sim.commands)
    assert all(np.max(np.abs(c.velocities)) <= 0.15 + 1e-9 for _, c in sim.commands)
    free = travel(ArmSim(R_CFG), 2.0, stroke([0.0, 0.0, 0.1], 0.4))
    assert d == pytest.approx(free, abs=0.002)  # the open-loop law: ~1.5 cm short


def test_stale_joint_states_pause_then_catch_up():
    sim = ArmSim(R_CFG)
    x0 = sim.tool()[0, 3]
    fn = stroke([0.0, 0.0, 0.1], 0.6)
    sim.run(0.3, fn, 0.009)
    sim.joint_states_fresh = False  # joint_states stop for 0.15 s mid-stroke
    sim.run(0.15, fn, 0.009)
    stale = [c for t, c in sim.commands if t > 0.3]
    assert stale and all('stale_joint_states' in c.events for c in stale)  # braking to rest at a_max
    assert not np.any(stale[-1].velocities)
    sim.joint_states_fresh = True
    sim.run(1.15, fn, 0.009)
    # the hand motion during the pause goes into the reference and is made up afterwards (the old
    # law ended ~2 cm short here); what the arm would have done in the first stale cycles is lost
    assert sim.tool()[0, 3] - x0 == pytest.approx(ideal_6cm(), abs=0.007)


def test_reference_stays_on_its_leash():
    # An arm that does not move: the reference may not run away with the hand (no stored jump).
    cfg = dataclasses.replace(R_CFG, max_tracking_error=0.01)
    sim = SlowArm(cfg, 0.0)
    sim.run(1.0, stroke([0.0, 0.0, 0.1], 1.0), 0.009)
    err = sim.ctrl.tracking_error
    assert err is not None and np.linalg.norm(err) <= 0.01 + 1e-9
    assert any('tracking_limit' in c.events for _, c in sim.commands)
    # once the arm works again it makes up at most the leash and the (equally leashed) pending
    # hand motion, no more: no jump
    sim.fraction = 1.0
    x0 = sim.tool()[0, 3]
    sim.run(1.0, lambda t: left_hand([0.0, 0.2, 0.1], stamp=100.0 + t), 0.009)  # hand still
    assert 0.005 < sim.tool()[0, 3] - x0 <= 0.0205


def test_ideal_arm_correction_is_idle():
    # On an ideal arm the reference equals the arm: the law is exactly the open-loop Algorithm 1.
    # (Without prediction: its lead makes an arm that follows a hand stopping dead brake past it,
    # which the correction then takes back; see test_prediction.py.)
    cfg = dataclasses.replace(R_CFG, prediction_time=0.0)
    a, b = ArmSim(cfg), ArmSim(dataclasses.replace(cfg, tracking_gain=0.0))
    for s in (a, b):
        s.run(1.0, stroke([0.03, 0.05, 0.1], 0.6), 0.0083)
    np.testing.assert_allclose(a.tool()[:3, 3], b.tool()[:3, 3], atol=5e-4)
    assert np.linalg.norm(a.ctrl.tracking_error) < 5e-4


def test_manipulating_rotation_shortfall_is_made_up():
    from hand_teleop_kinematics import so3

    def fn(t):
        a = 0.5 * min(t, 0.6)  # 0.3 rad about Unity up
        d = (np.sin(a), 0.0, np.cos(a))
        return left_hand([0.0, 0.2, 0.0], grab=0.0, direction=d, stamp=1.0 + t)

    def turn(sim):
        R0 = sim.tool()[:3, :3]
        sim.run(1.8, fn, 0.009)
        return so3.log(sim.tool()[:3, :3] @ R0.T)

    cfg = shipped_arm_config(MANIPULATING)
    # the ideal arm without prediction: with it, the turn stopping dead is braked past by up to
    # REST_ROTATION_ERROR, which is then left alone (the other side of the dead band)
    ideal = turn(ArmSim(dataclasses.replace(cfg, prediction_time=0.0)))
    np.testing.assert_allclose(ideal, [0.0, 0.0, -0.3], atol=0.02)
    for c in (cfg, dataclasses.replace(cfg, prediction_time=0.0)):
        np.testing.assert_allclose(turn(SlowArm(c, 0.8)), ideal, atol=0.007)  # REST_ROTATION_ERROR 0.005
    open_loop = turn(SlowArm(dataclasses.replace(cfg, tracking_gain=0.0), 0.8))
    assert abs(open_loop[2] - ideal[2]) > 0.03


def test_tracking_config_validation():
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, tracking_gain=-1.0)
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, tracking_gain=200.0)  # gain * dt > 1: more than a dead-beat step
    with pytest.raises(ValueError):
        dataclasses.replace(R_CFG, max_tracking_error=0.0)


def test_burst_of_late_frames_is_made_up():
    # Frames held up for 0.12 s (a stalled machine, rosbridge) and then delivered all at once:
    # their motion is made up (the old law spread it over one frame interval or, with a
    # > max_frame_interval gap between the frames it got to see, dropped it).
    class BurstArm(ArmSim):
        def run_burst(self, fn, t_hold, t_release, frame_dt):
            held = []
            t_end = t_release + 1.2
            next_frame = self.t
            while self.t < t_end:
                t_ev = min(next_frame, self.next_tick)
                self._advance(t_ev)
                if next_frame <= self.next_tick:
                    s = fn(self.t)
                    next_frame += frame_dt
                    if t_hold <= self.t < t_release:
                        held.append(s)
                        continue
                    for h in held + [s]:
                        self.ctrl.hand_frame(map_hand(h, self.mapping), self.t)
                    held = []
                self._step()

    from hand_teleop_control.hand_mapping import map_hand

    fn = stroke([0.0, 0.0, 0.1], 0.6)
    sim = BurstArm(R_CFG)
    x0 = sim.tool()[0, 3]
    sim.run_burst(fn, 0.25, 0.37, 0.009)
    assert sim.tool()[0, 3] - x0 == pytest.approx(ideal_6cm(), abs=0.002)


def test_old_joint_states_are_not_mistaken_for_a_shortfall():
    # joint_states 60 ms old (a loaded machine; still fresh for joint_state_timeout): the
    # measurement is compared with the reference as it was then, so the arm does not overdrive
    # (comparing with the current reference would "correct" v * age and overshoot).
    class LaggyArm(ArmSim):
        lag = 0.06

        def __init__(self, cfg, **kw):
            super().__init__(cfg, **kw)
            self.history = [(self.t, self.q.copy())]

        def _advance(self, t):
            super()._advance(t)
            self.history.append((t, self.q.copy()))

        def _step(self):
            t_m = self.t - self.lag
            q_old = next((q for t, q in reversed(self.history) if t <= t_m), self.history[0][1])
            cmd = self.ctrl.step(self.t, self.mode, q_old, t_m, self.qd)
            if cmd is not None:
                self.commands.append((self.t, cmd))
                self.qd = cmd.velocities
            self.next_tick = self.t + self.cfg.dt

    sim = LaggyArm(R_CFG)
    x0 = sim.tool()[0, 3]
    xs = []
    fn = stroke([0.0, 0.0, 0.1], 0.6)
    for _ in range(16):
        sim.run(0.1, fn, 0.009)
        xs.append(sim.tool()[0, 3] - x0)
    assert max(xs) < ideal_6cm() + 0.002  # without: ~4 mm overshoot here
    assert xs[-1] == pytest.approx(ideal_6cm(), abs=0.003)
