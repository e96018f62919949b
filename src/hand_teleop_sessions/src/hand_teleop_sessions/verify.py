"""Checks of a planned hand session: the ideal replay reaches the planned grasp with IK all along,
the open gripper keeps clear of the canister and tool0 of the table, the gesture classifier selects
the /system_mode events, and the arm nodes' control laws on an ideal arm (closed_loop) do the
planned grasp and place."""

import math
from typing import Dict, List, Optional, Tuple

import numpy as np

from hand_teleop_control.gestures import GestureClassifier, GestureConfig
from hand_teleop_control.hand_mapping import InvalidHand
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions.cell_geometry import gripper_clearance
from hand_teleop_sessions.closed_loop import replay_control_laws
from hand_teleop_sessions.ideal_replay import replay_ideal
from hand_teleop_sessions.session import Session, first_index, map_sample


def classify_gestures(session: Session, cfg=None) -> List[Tuple[float, str]]:
    """Mode changes the ROS-side classifier (gestures.GestureClassifier) selects from the
    gesture hand of the session: [(t, mode)]."""
    clf = GestureClassifier(cfg or GestureConfig())
    side = session.params.gesture_hand
    out = []
    for f in session.frames:
        s = f.hand(side)
        mh = None
        if s.is_present:
            try:
                mh = map_sample(s, side, session.mapping)
            except InvalidHand:
                mh = None
        m = clf.update(mh, f.t)
        if m is not None:
            out.append((f.t, m))
    return out


def verify(
    session: Session,
    every: int = 10,
    table_clearance: float = 0.06,
    closed_loop: bool = True,
    closed_loop_tolerance: float = 0.008,
    configs: Optional[dict] = None,
) -> List[str]:
    """Problems of a planned session (empty list = fine): the ideal replay must reach the
    planned grasp (< 5 mm, < 1 deg), every replayed pose must have an IK solution near the
    previous one (checked every `every` frames), the open gripper must keep 5 mm from the canister
    before the approach (gripper_clearance), tool0 must stay `table_clearance` m above the
    table top (3F palm half-height 0.055 m), the classifier must select the same modes as
    the /system_mode events, in the same order, and (closed_loop) the arm nodes' control laws
    on an ideal arm (closed_loop.replay_control_laws) must bring tool0 within closed_loop_tolerance
    [m] (and 4 deg) of the planned grasp and 1.5 x that of the planned place pose."""
    rr = replay_ideal(session)
    i_grasp = first_index(session, 'grasp')
    if i_grasp is None:
        return ['no grasp phase']
    problems = _grasp_problems(session, rr.poses[i_grasp])
    problems += _clearance_problems(session, rr, every)
    problems += _ik_and_table_problems(session, rr, every, table_clearance)
    problems += _gesture_problems(session)
    if closed_loop and not problems:
        for name, (err, ang) in closed_loop_errors(session, configs).items():
            tol = closed_loop_tolerance if name == 'grasp' else 1.5 * closed_loop_tolerance
            if err > tol or ang > 4.0:
                problems.append(f'control laws miss the {name} pose by {err * 1000:.1f} mm, {ang:.2f} deg')
    return problems


def closed_loop_errors(session: Session, configs: Optional[dict] = None) -> Dict[str, Tuple[float, float]]:
    """{'grasp' | 'placed': (m, deg)}: how far tool0 of the closed-loop replay is from the planned
    pose when the grasp and the release phases begin."""
    cl = replay_control_laws(session, configs)
    out = {}
    for name, phase in (('grasp', 'grasp'), ('placed', 'release')):
        i = first_index(session, phase)
        j = min(int(np.searchsorted(cl.times, session.frames[i].t)), len(cl.times) - 1)
        T, G = cl.poses[j], session.targets[name]
        out[name] = (float(np.linalg.norm(T[:3, 3] - G[:3, 3])), math.degrees(so3.angle_between(T[:3, :3], G[:3, :3])))
    return out


def _phase_at(session: Session, i: int) -> str:
    return session.frames[i].hand(session.params.arm_hand).phase


def _grasp_problems(session: Session, Tg) -> List[str]:
    T_grasp = session.targets['grasp']
    err = np.linalg.norm(Tg[:3, 3] - T_grasp[:3, 3])
    ang = so3.angle_between(Tg[:3, :3], T_grasp[:3, :3])
    problems = []
    if err > 0.005:
        problems.append(f'grasp position error {err * 1000:.1f} mm')
    if ang > math.radians(1.0):
        problems.append(f'grasp orientation error {math.degrees(ang):.2f} deg')
    return problems


def _clearance_problems(session: Session, rr, every: int) -> List[str]:
    i_app = first_index(session, 'approach')
    for i in range(0, i_app if i_app is not None else 0, every):
        c = gripper_clearance(rr.poses[i], session.scene)
        if c < 0.005:
            return [
                f't={rr.times[i]:.2f} s ({_phase_at(session, i)}): '
                f'open gripper {c * 1000:.0f} mm from the canister before the approach'
            ]
    return []


def _ik_and_table_problems(session: Session, rr, every: int, table_clearance: float) -> List[str]:
    q = np.array(session.scene.q0, dtype=float)
    for i in range(0, len(rr.poses), every):
        r = kin.inverse_nearest(rr.poses[i], q)
        if r.status != kin.OK:
            return [f't={rr.times[i]:.2f} s ({_phase_at(session, i)}): IK {r.status}']
        if np.max(np.abs(r.q - q)) > 0.5:
            return [f't={rr.times[i]:.2f} s: IK branch jump']
        q = r.q
        if rr.poses[i][2, 3] - table_clearance < session.scene.table_top_z:
            return [f't={rr.times[i]:.2f} s: tool0 {rr.poses[i][2, 3]:.3f} m too close to the table']
    return []


def _gesture_problems(session: Session) -> List[str]:
    modes = [m for _, m in classify_gestures(session)]
    want = [m for _, m in sorted(session.mode_events)]
    if modes != want:
        return [f'gesture classifier selects {modes}, /system_mode events are {want}']
    return []
