"""The state machines ArmController composes, each on its own: displacement budget, execution
reference, prediction lead, workspace clamp and the command stream the limits start from."""

import math

import numpy as np
import pytest

from hand_teleop_control import safety
from hand_teleop_control.arm_budget import DisplacementBudget
from hand_teleop_control.arm_prediction import HandPredictor
from hand_teleop_control.arm_reference import ExecutionReference
from hand_teleop_control.arm_stream import CommandStream
from hand_teleop_control.arm_workspace import WorkspaceClamp
from hand_teleop_kinematics import so3

DT = 0.008


def pose(p, R=np.eye(3)):
    B = np.eye(4)
    B[:3, :3], B[:3, 3] = R, p
    return B


def test_budget_spreads_a_frame_over_its_interval_and_never_overshoots():
    b = DisplacementBudget(DT, 0.1, 0.03, 0.3)
    b.consume(0.0)
    b.add(np.array([0.01, 0.0, 0.0]), np.zeros(3), 0.02, rotation=False)
    np.testing.assert_allclose(b.v, [0.5, 0.0, 0.0])
    assert b.step_amount(0.01, 0.02, b.pending_p, b.v) == pytest.approx([0.004, 0.0, 0.0])
    b.cmd_v = np.array([0.5, 0.0, 0.0])
    assert b.consume(0.016) == pytest.approx(0.016)
    np.testing.assert_allclose(b.pending_p, [0.002, 0.0, 0.0], atol=1e-15)
    # overdue: no more than what is pending
    np.testing.assert_allclose(b.step_amount(0.03, 0.02, b.pending_p, b.v), [0.002, 0.0, 0.0], atol=1e-15)


def test_budget_leash_drops_the_excess():
    dropped = []
    b = DisplacementBudget(DT, 0.1, 0.03, 0.3, on_drop=lambda d, i: dropped.append((d.copy(), i)))
    b.add(np.array([0.05, 0.0, 0.0]), np.zeros(3), 0.01, rotation=False)
    np.testing.assert_allclose(b.pending_p, [0.03, 0.0, 0.0])
    np.testing.assert_allclose(dropped[0][0], [-0.02, 0.0, 0.0])
    b.clear()
    assert not b.pending_p.any() and not b.v.any() and not b.cmd_v.any()


def test_reference_anchors_follows_and_stays_on_its_leash():
    ref = ExecutionReference(0.03, 0.3)
    assert not ref.anchored
    e, er = ref.update(pose([0.3, 0.1, 0.4]), 0.0, 0.0)
    assert ref.anchored and not e.any() and not er.any() and ref.events == []
    ref.advance(np.array([0.05, 0.0, 0.0]))
    e, _ = ref.update(pose([0.3, 0.1, 0.4]), 0.01, 0.01)
    np.testing.assert_allclose(e, [0.03, 0.0, 0.0])
    assert ref.events == ['tracking_limit']
    ref.rotate(np.array([0.0, 0.0, 0.5]))
    _, er = ref.update(pose([0.3, 0.1, 0.4]), 0.02, 0.02)
    assert math.sqrt(er.dot(er)) == pytest.approx(0.3)
    ref.clear()
    assert not ref.anchored


def test_reference_error_uses_the_reference_as_it_was_at_the_measurement():
    ref = ExecutionReference(0.03, 0.3)
    ref.update(pose([0.0, 0.0, 0.5]), 0.0, 0.0)
    ref.advance(np.array([0.01, 0.0, 0.0]))
    e, _ = ref.update(pose([0.0, 0.0, 0.5]), 0.01, 0.0)  # joint_states from t = 0
    assert not e.any()


def test_prediction_lead_telescopes():
    p = HandPredictor(0.024, 5.0, rotation=False)
    ins, outs = [], []
    for k in range(200):
        d = np.array([0.001 if k < 100 else 0.0, 0.0, 0.0])  # 0.1 m/s for 1 s, then at rest
        ins.append(d)
        outs.append(p.predict(d, np.zeros(3), 0.01)[0])
    assert sum(o[0] for o in outs[:100]) > sum(i[0] for i in ins[:100])  # leads while moving
    assert sum(o[0] for o in outs) == pytest.approx(sum(i[0] for i in ins), abs=1e-6)


def test_workspace_clamp_keeps_the_tcp_above_the_floor():
    box = safety.WorkspaceBox(-0.9, 0.9, -0.9, 0.9, 0.3, 1.0)
    c = WorkspaceClamp(box, (0.0, 0.0, 0.0), 0.5, DT)
    B = pose([0.4, 0.0, 0.31])
    B_next = pose([0.4, 0.0, 0.25])
    shift = c.clamp(B, B_next)
    assert shift is not None and B_next[2, 3] >= 0.3
    assert 0.31 - B_next[2, 3] == pytest.approx(c.brake * math.sqrt(0.01))  # braking towards the wall
    assert c.clamp(B, pose([0.401, 0.0, 0.31])) is None  # a small step inside
    # the TCP point, not tool0: tool0 pointing down with a 0.2 m finger offset
    R_down = so3.exp([math.pi, 0.0, 0.0])
    c2 = WorkspaceClamp(box, (0.0, 0.0, 0.2), 0.5, DT)
    assert c2.clamp(pose([0.4, 0.0, 0.55], R_down), pose([0.4, 0.0, 0.45], R_down)) is not None


def test_command_stream_start():
    s = CommandStream(DT, 0.1, 3.0)
    qd_prev = np.full(6, 0.2)
    v, step = s.limiter_start(1.0, 0.99, qd_prev, None)  # no stream: this node's own last command
    assert v is qd_prev and step == pytest.approx(0.008)
    v, step = s.limiter_start(1.0, None, qd_prev, [0.1] * 6)  # activation: the measured speed
    np.testing.assert_allclose(v, [0.1] * 6)
    s.observe([0.5] * 6, 0.995, 3.0)  # the other node commanded later
    v, step = s.limiter_start(1.0, 0.99, qd_prev, None)
    np.testing.assert_allclose(v, [0.5] * 6)
    assert step == pytest.approx(0.005)
    s.observe([0.0] * 6, 0.996, 40.0)  # a stop, braking from 0.5 at 40 rad/s^2
    v, _ = s.limiter_start(1.0, 0.99, qd_prev, None)
    np.testing.assert_allclose(v, safety.decelerate_to_rest(np.full(6, 0.5), 40.0, 0.004))
    s.observe([math.nan] * 6, 0.997, 3.0)  # ignored
    v2, _ = s.limiter_start(1.0, 0.99, qd_prev, None)
    np.testing.assert_array_equal(v, v2)
