"""Scene-aware planner of a human hand session for the canister pick-and-place (pure, no ROS).

The task is planned in the robot `base_link` frame (REP 103: x forward, z up, m) from the scene
(canister pose, table top height, place target, initial joints Q0), then expressed as Human_Orion
hands in the Unity world frame (left-handed, x right, y up, z forward, m) through the INVERSE of
the control nodes' configurable hand mapping (hand_mapping.HandMapping: v_base = M v_unity,
positions times `scale`): a base_link displacement d becomes the palm displacement M^T d / scale,
a base_link rotation R the palm-vector rotation M^T R M. Only displacements and orientation changes
drive the control laws, so the hands work around comfortable home points in front of the operator.

Hands: the ARM hand (default left, as the paper's thumb rule "normal x direction (left hand)"
implies) drives the arm; the GESTURE hand (default right, as in the paper's mode selection) makes
the mode gestures, entering the Leap's view for each gesture and leaving it afterwards. With
arm_hand == gesture_hand one hand does both.

Phases (HandSample.phase of the arm hand):
  idle -> gesture_reaching (thumbs-up; /system_mode "reaching")
  -> reach_k / reanchor_k strokes: the fist (grab >= 0.9, the clutch of Algorithm 1) carries the
     arm; the relaxed hand (grab ~0.45: not flat, so never the open-hand gesture) moves back.
     EE displacement = sum of palm displacements while the fist is closed (times `scale`).
     Route: straight to the pre-grasp, or first straight back if the open gripper would brush
     the canister on the way (path_clear); stroke durations keep the planned peak joint speeds
     under joint_speed_fraction of the control nodes' qd_max (joint_limited_duration).
  -> position_hand (relaxed, re-centres the hand for the manipulating stretch, which has no clutch)
  -> gesture_manipulating (all fingers stretched = flat open hand, grab ~0;
     /system_mode "manipulating/grasping")
  -> wrist_rotate (yaw to the approach direction, levelled; at the shortest standoff where the
     turning open gripper clears the canister) -> approach
  -> grasp (grab ramps to ~0.97: the gripper closes, Algorithm 3) -> lift -> hold_lifted -> carry
  -> lower -> release (grab back to ~0) -> retreat (straight back) -> retreat_up -> idle
  -> withdrawn (hand leaves the view).
The grasp: tool0 z horizontal towards the canister axis (side grasp; the 3F fingers close along
tool0 x, here horizontal), the canister axis `grasp_offset` (0.115 m) along tool0 z,
`grasp_height` above the table top; the carry/place poses use `held_offset` and `held_lateral`
(where the held canister ends up in tool0). Both were measured in the ur5_sim pybullet world
(scripts/physics_check_session.py; src/hand_teleop_description/urdf: finger bases 0.086 m, open fingertips
~0.2 m out along tool0 z, +-0.085 m to the sides).

Same seed + scene + params -> the same session, bit for bit (signals: synthesis.py).
"""

import math
from typing import Callable, List, Optional, Tuple

import numpy as np

from hand_teleop_common.vocabulary import MANIPULATING, REACHING
from hand_teleop_control.hand_mapping import HandMapping
from hand_teleop_kinematics import so3
from hand_teleop_kinematics import ur5_kinematics as kin
from hand_teleop_sessions.cell_geometry import grasp_rotation, gripper_clearance, path_clear, pose, rot_z
from hand_teleop_sessions.inverse_mapping import unity_delta_from_base, unity_rotation_from_base
from hand_teleop_sessions.min_jerk import mj_duration
from hand_teleop_sessions.plan_params import PlanParams
from hand_teleop_sessions.scene import Scene
from hand_teleop_sessions.session import U_RIGHT, U_UP, HandState, Segment, Session
from hand_teleop_sessions.synthesis import GESTURE_IN, GESTURE_OUT, R_THUMBS_UP, sample_frames


def joint_limited_duration(Ta, Tb, q_ref, qd_budget, samples: int = 12) -> Tuple[float, np.ndarray]:
    """Shortest minimum-jerk duration [s] of the straight tool0 move Ta -> Tb (position lerp,
    rotation geodesic) whose peak joint speeds stay within qd_budget [rad/s]; and q at Tb.
    Peak of a minimum-jerk path parameter rate is 1.875 / T."""
    q = np.asarray(q_ref, dtype=float)
    rl = so3.log(Ta[:3, :3].T @ Tb[:3, :3])
    worst = 0.0
    for k in range(1, samples + 1):
        s = k / samples
        T = pose(Ta[:3, :3] @ so3.exp(s * rl), Ta[:3, 3] + s * (Tb[:3, 3] - Ta[:3, 3]))
        r = kin.inverse_nearest(T, q)
        if r.q is None:
            return 0.0, q  # unreachable: verify() reports it
        worst = max(worst, float(np.max(np.abs(r.q - q) * samples / np.asarray(qd_budget))))
        q = r.q
    return 1.875 * worst, q


class _Builder:
    def __init__(self, state: HandState):
        self.t = 0.0
        self.state = state
        self.segments: List[Segment] = []

    def add(self, dur, phase, palm=None, rot=None, grab=None, shape=None, driving=False):
        a = self.state
        b = HandState(
            a.palm.copy() if palm is None else np.asarray(palm, dtype=float),
            a.rot.copy() if rot is None else np.asarray(rot, dtype=float),
            a.grab if grab is None else float(grab),
            a.shape if shape is None else shape,
        )
        rl = so3.log(a.rot.T @ b.rot)
        self.segments.append(Segment(self.t, float(dur), phase, a, b, rl, driving))
        self.t += float(dur)
        self.state = b
        return self.segments[-1]


def _stroke_split(total: np.ndarray, n: int, rng) -> List[np.ndarray]:
    """n strokes summing exactly to `total`, lengths varying +-15 %, slight sideways wobble."""
    w = 1.0 + 0.15 * rng.uniform(-1.0, 1.0, n)
    w /= w.sum()
    strokes = [total * wi for wi in w]
    norm = np.linalg.norm(total)
    if norm > 1e-6 and n > 1:
        perp = np.cross(total / norm, U_UP)
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(total / norm, U_RIGHT)
        perp /= np.linalg.norm(perp)
        wob = rng.uniform(-0.1, 0.1, n) * norm / n
        wob -= wob.mean()
        strokes = [s + wi * perp for s, wi in zip(strokes, wob)]
    return strokes


def plan_session(
    scene: Scene,
    seed: int,
    mapping: Optional[HandMapping] = None,
    params: Optional[PlanParams] = None,
    forward: Optional[Callable] = None,
) -> Session:
    """Plan the whole pick-and-place hand session (deterministic for seed, scene, params)."""
    forward = forward or kin.forward
    mapping = mapping or HandMapping()
    P = params or PlanParams()
    if P.arm_hand not in ('left', 'right') or P.gesture_hand not in ('left', 'right'):
        raise ValueError('arm_hand and gesture_hand must be "left" or "right"')
    two_hands = P.arm_hand != P.gesture_hand
    rng = np.random.default_rng(seed)

    # ---- robot-frame targets (base_link, tool0)
    T0 = np.asarray(forward(scene.q0), dtype=float)
    R0, p0 = T0[:3, :3], T0[:3, 3]
    c = np.array([scene.canister_xy[0], scene.canister_xy[1], scene.table_top_z + P.grasp_height])
    radial = math.atan2(c[1], c[0])
    off = math.radians(rng.uniform(*P.approach_yaw_offset)) * (1 if rng.uniform() < 0.5 else -1)
    Rg = grasp_rotation(radial + off)
    zg = Rg[:, 2]
    p_grasp = c - P.grasp_offset * zg
    # the wrist rotation (about tool0) happens at the pre-grasp, back along the approach: the
    # shortest standoff (from min_standoff up to standoff) at which the turning open gripper
    # clears the canister (closer to the base costs manipulability)
    rot_log = so3.log(R0.T @ Rg)
    standoff = P.standoff
    for cand in np.arange(P.min_standoff, P.standoff + 1e-9, 0.01):
        p_c = p_grasp - cand * zg
        if all(
            gripper_clearance(pose(R0 @ so3.exp(f * rot_log), p_c), scene) >= 0.02 for f in np.linspace(0.0, 1.0, 15)
        ):
            standoff = float(cand)
            break
    p_pre = p_grasp - standoff * zg
    place = np.array([scene.place_xy[0], scene.place_xy[1], c[2] + P.place_drop])
    # the wrist turns during the carry so the gripper meets the place target as it met the
    # canister (same yaw relative to the radial direction): keeps the arm well-conditioned
    d_yaw = math.atan2(place[1], place[0]) - radial if P.carry_turn else 0.0
    d_yaw = (d_yaw + math.pi) % (2 * math.pi) - math.pi
    Rp = rot_z(d_yaw) @ Rg
    zp = Rp[:, 2]
    lift = np.array([0.0, 0.0, P.lift_height])
    p_lift = p_grasp + lift
    held = P.held_offset * zp + P.held_lateral * Rp[:, 0]  # tool0 -> held canister axis
    p_carry = place - held + lift
    p_place = place - held
    p_back = p_place - P.retreat * zp
    p_retreat = p_back + np.array([0.0, 0.0, P.retreat_up])
    targets = {
        'start': T0,
        'pre_grasp': pose(R0, p_pre),
        'pre_grasp_rotated': pose(Rg, p_pre),
        'grasp': pose(Rg, p_grasp),
        'lifted': pose(Rg, p_lift),
        'carried': pose(Rp, p_carry),
        'placed': pose(Rp, p_place),
        'backed_off': pose(Rp, p_back),
        'retreated': pose(Rp, p_retreat),
    }

    # ---- arm-hand plan (Unity)
    side_sign = -1.0 if P.arm_hand == 'left' else 1.0
    home = np.array([side_sign * abs(P.palm_home[0]), P.palm_home[1], P.palm_home[2]])
    I = np.eye(3)
    b = _Builder(HandState(home.copy(), I.copy(), P.relaxed_grab, 'relaxed'))
    b.add(P.start_idle, 'idle')
    mode_events: List[Tuple[float, str]] = []
    windows: List[Tuple[float, float, str]] = []

    def gesture(shape, mode, phase, driving_after):
        if two_hands:
            t_in = b.t
            windows.append((t_in, t_in + GESTURE_IN + P.gesture_hold + GESTURE_OUT, shape))
            mode_events.append((t_in + GESTURE_IN + P.mode_event_delay, mode))
            b.add(GESTURE_IN + P.mode_event_delay, phase)
            b.add(P.gesture_hold - P.mode_event_delay + GESTURE_OUT, phase, driving=driving_after)
        elif shape == 'thumbs_up':
            r_tu = R_THUMBS_UP if P.gesture_hand == 'right' else R_THUMBS_UP.T
            b.add(0.45, phase, rot=r_tu, grab=P.thumbs_grab, shape='thumbs_up')
            mode_events.append((b.t + P.mode_event_delay, mode))
            b.add(P.gesture_hold, phase)
            b.add(0.25, phase, grab=P.relaxed_grab, shape='relaxed')  # open first ...
            b.add(0.4, phase, rot=I)  # ... then turn
        else:
            b.add(0.35, phase, grab=P.open_grab, shape='open')
            mode_events.append((b.t + P.mode_event_delay, mode))
            b.add(P.gesture_hold, phase, driving=driving_after)

    # mode gesture: thumbs-up -> reaching
    gesture('thumbs_up', REACHING, 'gesture_reaching', False)
    b.add(0.3, 'idle')

    def palm_speed(v):
        """Palm peak speed, capped so the gripper (scale x palm) stays under ee_peak_speed."""
        return min(v, P.ee_peak_speed / mapping.scale)

    # reaching strokes with the fist clutch
    # route: straight to the pre-grasp, or first straight back (along -tool z) if the open
    # gripper would brush the canister on the direct way
    waypoints = [p0, p_pre]
    z0h = np.array([R0[0, 2], R0[1, 2], 0.0])
    z0h /= max(np.linalg.norm(z0h), 1e-9)
    for back in (P.reach_back, 1.5 * P.reach_back):
        if path_clear(R0, waypoints, scene):
            break
        waypoints = [p0, p0 - back * z0h, p_pre]
    targets['reach_route'] = np.array(waypoints)
    strokes = []
    for a, b_ in zip(waypoints, waypoints[1:]):
        du = unity_delta_from_base(mapping, b_ - a)
        n = max(1, int(math.ceil(np.linalg.norm(du) / P.max_stroke)))
        strokes += _stroke_split(du, n, rng)
    if len(strokes) < P.min_strokes:
        strokes = _stroke_split(sum(strokes), P.min_strokes, rng)
    qd_budget = P.joint_speed_fraction * np.asarray(P.joint_speed_limit, dtype=float)
    q_now = np.array(scene.q0, dtype=float)
    ee = p0.copy()
    M = np.asarray(mapping.unity_to_base, dtype=float)
    for k, d in enumerate(strokes):
        ee_next = ee + mapping.scale * (M @ d)
        t_joint, q_now = joint_limited_duration(pose(R0, ee), pose(R0, ee_next), q_now, qd_budget)
        ee = ee_next
        start = home - 0.5 * d + rng.normal(0.0, 0.01, 3)
        dist = np.linalg.norm(start - b.state.palm)
        b.add(mj_duration(dist, P.return_peak_speed, 0.5), 'position_hand' if k == 0 else f'reanchor_{k}', palm=start)
        b.add(0.2 + 0.1 * rng.uniform(), f'reach_{k}')
        b.add(0.25, f'reach_{k}', grab=P.fist_grab, shape='fist')
        b.add(0.15, f'reach_{k}', driving=True)
        b.add(
            max(t_joint, mj_duration(np.linalg.norm(d), palm_speed(P.reach_peak_speed))),
            f'reach_{k}',
            palm=start + d,
            driving=True,
        )
        b.add(P.stroke_settle, f'reach_{k}', driving=True)  # filters settle before the clutch opens
        b.add(0.25, f'reach_{k}', grab=P.relaxed_grab, shape='relaxed')

    # manipulating stretch (no clutch): centre its hand path on the home point
    R_rot_u = unity_rotation_from_base(mapping, Rg @ R0.T)
    legs = [
        ('approach', p_grasp - p_pre, palm_speed(P.fine_peak_speed)),
        ('lift', lift, palm_speed(P.carry_peak_speed)),
        ('carry', p_carry - p_lift, palm_speed(P.carry_peak_speed)),
        ('lower', p_place - p_carry, palm_speed(P.fine_peak_speed)),
        ('retreat', p_back - p_place, palm_speed(P.carry_peak_speed)),
        ('retreat_up', p_retreat - p_back, palm_speed(P.carry_peak_speed)),
    ]
    R_carry_u = unity_rotation_from_base(mapping, rot_z(d_yaw))
    rel = [np.zeros(3)]
    for _, d, _ in legs:
        rel.append(rel[-1] + unity_delta_from_base(mapping, d))
    rel = np.array(rel)
    m_start = home - 0.5 * (rel.min(axis=0) + rel.max(axis=0))
    dist = np.linalg.norm(m_start - b.state.palm)
    b.add(mj_duration(dist, P.return_peak_speed, 0.6), 'position_hand', palm=m_start)
    b.add(0.3, 'position_hand')
    if two_hands:  # flat arm hand before the mode switch: the gripper must stay open
        b.add(0.35, 'position_hand', grab=P.open_grab, shape='open')
        b.add(0.2, 'position_hand')
    # all fingers stretched -> manipulating/grasping
    gesture('open', MANIPULATING, 'gesture_manipulating', True)

    angle = float(np.linalg.norm(so3.log(R_rot_u)))
    t_joint, q_now = joint_limited_duration(pose(R0, p_pre), pose(Rg, p_pre), q_now, qd_budget)
    b.add(max(0.8, t_joint, 1.875 * angle / P.rotate_rate), 'wrist_rotate', rot=R_rot_u, driving=True)
    b.add(0.3, 'wrist_rotate', driving=True)
    palm = b.state.palm.copy()
    T_ee = pose(Rg, p_pre)
    for phase, d, speed in legs:
        du = unity_delta_from_base(mapping, d)
        T_next = pose(rot_z(d_yaw) @ T_ee[:3, :3] if phase == 'carry' else T_ee[:3, :3], T_ee[:3, 3] + d)
        t_joint, q_now = joint_limited_duration(T_ee, T_next, q_now, qd_budget)
        T_ee = T_next
        if phase == 'lift':  # close the hand first: grab ramp -> gripper closes
            b.add(0.4, 'grasp', driving=True)
            b.add(1.0, 'grasp', grab=P.fist_grab, shape='fist', driving=True)
            b.add(0.8, 'grasp', driving=True)
        if phase == 'retreat':
            b.add(0.4, 'release', driving=True)
            b.add(0.8, 'release', grab=P.open_grab, shape='open', driving=True)
            b.add(P.release_wait, 'release', driving=True)  # fingers open before moving away
        palm = palm + du
        dur = max(t_joint, mj_duration(np.linalg.norm(du), speed, 0.6))
        if phase == 'carry':
            dur = max(dur, 1.875 * abs(d_yaw) / P.rotate_rate)
            b.add(dur, phase, palm=palm, rot=R_carry_u @ b.state.rot, driving=True)
        else:
            b.add(dur, phase, palm=palm, driving=True)
        if phase == 'lift':
            b.add(P.hold_lifted, 'hold_lifted', driving=True)
        else:
            b.add(0.4, phase, driving=True)
    b.add(0.6, 'idle', driving=True)
    withdraw_t = b.t
    b.add(P.end_idle, 'withdrawn')
    duration = b.t

    frames = sample_frames(b.segments, windows, withdraw_t, duration, P, rng)
    return Session(frames, mode_events, b.segments, windows, targets, mapping, scene, P, seed, duration)
