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

Human-like signals: minimum-jerk profiles (10s^3 - 15s^4 + 6s^5), physiological tremor (sums of
8-12 Hz sinusoids, sub-mm), Leap noise (white, fractions of a mm; small angular noise on the palm
vectors), jittered ~110 Hz sampling (100-120 Hz), and tracking drop-outs (is_present false for
50-300 ms) placed only where the arm hand does not drive the arm (idle, re-anchoring strokes):
the control nodes re-anchor after a drop-out, so a drop-out while driving would lose motion.
Same seed + scene + params -> the same session, bit for bit.

Hand shapes for the ROS-side classifier (gestures.py: grab, pinch and the thumb-side axis of H;
Human_Orion has no finger list): thumbs-up = fist (grab ~0.95, pinch ~0.05) with the palm facing
the midline (right hand: normal along Unity -x -> base_link +y, thumb axis d x n = up);
open hand = grab ~0.02, pinch 0, palm down. sphere_radius / palm_width follow the shape.

`replay_ideal()` integrates a session through ideal Algorithms 1-3 (no lag, no limits);
`replay_control_laws()` drives the project's ArmControllers (filters, clutch, limits) with it on an
ideal arm; `verify()` uses both (grasp reached, IK all along, gripper clear of the canister and the
table, the gesture classifier selects the /system_mode events).
"""
import math
from dataclasses import dataclass, replace
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from hand_teleop_kinematics import so3
from hand_teleop_control.hand_mapping import HandMapping

REACHING = 'reaching'
MANIPULATING = 'manipulating/grasping'
CLUTCH_GRAB = 0.9          # c1 of Algorithm 1
GRIP_GRAB = 0.1            # c2 of Algorithm 3 (f_P = 0 below)

# Unity world axes (numeric coordinates; Unity is left-handed: x right, y up, z forward)
U_RIGHT = np.array([1.0, 0.0, 0.0])
U_UP = np.array([0.0, 1.0, 0.0])
U_FORWARD = np.array([0.0, 0.0, 1.0])


# ----------------------------------------------------------------------------------------- scene
@dataclass
class Scene:
    """The robot cell, all in base_link [m] unless stated."""
    canister_xy: Tuple[float, float] = (0.60, 0.25)   # canister axis
    canister_radius: float = 0.033
    canister_height: float = 0.115
    table_top_z: float = 0.0                           # table top height in base_link
    place_xy: Tuple[float, float] = (0.50, -0.20)      # where the canister axis must end
    q0: Tuple[float, ...] = (-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324)  # rad


def scene_from_dict(d: dict) -> Scene:
    """Scene from the simulator's scene.yaml content (src/hand_teleop_description/config/scene.yaml: positions in
    base_link, the robot bolted to the table top, so the table top is base_link z = 0;
    `table_height` is the table above the floor and does not move base_link)."""
    s = Scene()
    if 'canister_xy' in d:
        s.canister_xy = tuple(float(x) for x in d['canister_xy'][:2])
    s.canister_radius = float(d.get('canister_radius', s.canister_radius))
    s.canister_height = float(d.get('canister_height', s.canister_height))
    s.table_top_z = float(d.get('table_top_z', s.table_top_z))
    for key in ('place_target_xyz', 'place_target_xy', 'place_xy'):
        if key in d:
            s.place_xy = tuple(float(x) for x in d[key][:2])
            break
    if 'q0' in d:
        s.q0 = tuple(float(x) for x in d['q0'])
        if len(s.q0) != 6:
            raise ValueError(f'scene q0 must have 6 joint angles, got {len(s.q0)}')
    for name in ('canister_xy', 'place_xy', 'q0'):
        if not all(math.isfinite(x) for x in getattr(s, name)):
            raise ValueError(f'scene {name} must be finite')
    return s


def load_scene(path) -> Scene:
    import yaml
    with open(path) as f:
        return scene_from_dict(yaml.safe_load(f) or {})


# ------------------------------------------------------------------------------------ parameters
@dataclass
class PlanParams:
    """Planner parameters (units in the comments). Hand speeds are palm speeds in Unity."""
    rate_hz: float = 110.0                 # Hz, mean Leap frame rate
    rate_jitter: float = 0.0008            # s, std of the frame interval (Leap rate is uneven)
    palm_home: Tuple[float, float, float] = (-0.12, 1.0, 0.35)  # Unity m, arm hand, seated
    max_stroke: float = 0.16               # m (hand), longest comfortable clutched stroke
    min_strokes: int = 2                   # reaching always shows re-anchoring
    reach_peak_speed: float = 0.22         # m/s, palm peak speed in reaching strokes
    return_peak_speed: float = 0.30        # m/s, re-anchoring strokes (arm does not move)
    fine_peak_speed: float = 0.08          # m/s, fine approach
    carry_peak_speed: float = 0.12         # m/s, lift/carry/lower
    rotate_rate: float = 0.35              # rad/s, mean wrist rotation rate
    joint_speed_limit: Tuple[float, ...] = (1.0, 1.0, 1.5, 2.0, 2.0, 2.0)  # rad/s, control nodes' qd_max
    joint_speed_fraction: float = 0.5      # planned peak joint speeds stay below this share of it
    ee_peak_speed: float = 0.22            # m/s, cap of the gripper's planned peak speed (any scale)
    carry_turn: bool = True                # turn the wrist during the carry to face the place radially
    reach_back: float = 0.10               # m, back-off before a sideways reach past the canister
    stroke_settle: float = 0.35            # s, fist held still at the end of a reaching stroke
    grasp_offset: float = 0.115            # m, tool0 -> canister axis along tool0 z at the grasp
    held_offset: float = 0.122             # m, the same once held: in the ur5_sim world the closed
                                           # 3F holds the canister axis 0.120-0.124 m out along tool0 z
                                           # (/sim truth of 6 closed-loop runs, 2 scenes)
    held_lateral: float = 0.006            # m, and 0.004-0.008 m along tool0 x (the single middle
                                           # finger pushes it against the two others: off-centre)
    grasp_height: float = 0.07             # m, tool0 axis height above the table top at the grasp
    min_standoff: float = 0.08             # m, shortest pre-grasp standoff tried
    standoff: float = 0.20                 # m, longest pre-grasp standoff (the open 3F, fingertips
                                           # ~0.22 m out and +-0.10 m wide, can always turn there about
                                           # tool0 without touching the canister)
    approach_yaw_offset: Tuple[float, float] = (8.0, 18.0)  # deg, |extra yaw| vs the radial direction
    lift_height: float = 0.10              # m
    hold_lifted: float = 2.8               # s
    place_drop: float = 0.004              # m, released this high above the grasp height
    retreat: float = 0.10                  # m, straight back along the approach after release
    retreat_up: float = 0.05               # m, then up
    release_wait: float = 3.0              # s, hand held still after opening: Algorithm 3 opens at the
                                           # floor speed once the grab stops changing (slow fingers)
    fist_grab: float = 0.97                # grab strength of a closed fist (noise keeps it < 1)
    relaxed_grab: float = 0.45             # relaxed, partly curled hand (no gesture)
    open_grab: float = 0.02                # flat open hand
    thumbs_grab: float = 0.95
    grab_noise: float = 0.006              # std of grab strength noise
    tremor_amp: Tuple[float, float] = (0.00015, 0.0004)  # m, per-axis tremor amplitude range
    tremor_freq: Tuple[float, float] = (8.0, 12.0)       # Hz
    position_noise: float = 0.00015        # m, std of Leap position noise per axis
    angle_noise: float = 0.0010            # rad, std of palm vector angular noise
    velocity_noise: float = 0.004          # m/s, std of palm velocity noise
    n_dropouts: int = 3
    dropout_s: Tuple[float, float] = (0.05, 0.30)   # s
    gesture_hold: float = 0.9              # s a mode gesture is held
    mode_event_delay: float = 0.30         # s from gesture onset to Unity's /system_mode message
    start_idle: float = 1.5                # s of idle hand at the start
    end_idle: float = 1.0                  # s after the hand left the view
    arm_hand: str = 'left'                 # hand that drives the arm
    gesture_hand: str = 'right'            # hand that makes the mode gestures
    gesture_palm_home: Tuple[float, float, float] = (0.15, 1.0, 0.33)  # Unity m, gesture hand


# ------------------------------------------------------------------------------------ hand model
@dataclass
class HandState:
    palm: np.ndarray               # Unity m (smooth, before noise)
    rot: np.ndarray                # 3x3 numeric rotation applied to the reference palm vectors
    grab: float
    shape: str                     # 'relaxed' | 'fist' | 'thumbs_up' | 'open'


# reference palm vectors (Unity numeric): palm down, fingers forward
N_DOWN = -U_UP
D_FWD = U_FORWARD
# thumbs-up of a right hand: palm turned to face the midline (normal along Unity -x)
R_THUMBS_UP = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # -90 deg about z_u


@dataclass
class Segment:
    t0: float
    dur: float
    phase: str
    a: HandState
    b: HandState
    rot_log: np.ndarray            # rotation vector (Unity numeric) from a.rot to b.rot
    driving: bool                  # the arm hand drives the arm in this segment


def min_jerk(s):
    s = min(1.0, max(0.0, s))
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def min_jerk_rate(s):
    if s <= 0.0 or s >= 1.0:
        return 0.0
    return 30.0 * s * s * (1.0 - s) * (1.0 - s)


def mj_duration(dist, peak_speed, minimum=0.3):
    """Minimum-jerk duration for a peak speed (peak = 1.875 dist / T)."""
    return max(minimum, 1.875 * dist / max(peak_speed, 1e-6))


@dataclass
class HandSample:
    """One hand of one Leap frame (Unity world frame, m, m/s)."""
    is_present: bool
    palm_center: np.ndarray
    palm_velocity: np.ndarray
    palm_normal: np.ndarray
    palm_direction: np.ndarray
    grab_strength: float
    pinch_strength: float
    sphere_radius: float
    palm_width: float
    time_visible: float
    hand_id: int
    phase: str

    def to_hand_fields(self) -> dict:
        """Fields for session_bag.make_hand (Hand_Orion)."""
        if not self.is_present:
            return {'is_present': False}
        return dict(
            is_present=True, lmc_hand_id=self.hand_id, time_visible=self.time_visible,
            confidence=1.0, grab_strength=self.grab_strength, pinch_strength=self.pinch_strength,
            palm_velocity=self.palm_velocity.tolist(), palm_center=self.palm_center.tolist(),
            palm_width=self.palm_width, sphere_radius=self.sphere_radius,
            palm_normal=self.palm_normal.tolist(), palm_direction=self.palm_direction.tolist())


ABSENT = HandSample(False, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, 0.0,
                    0.0, 0, '')


@dataclass
class Frame:
    """One Leap frame as Unity publishes it (one Human_Orion)."""
    t: float                       # s since the session start
    frame_id: int                  # Leap frame id
    fps: float                     # Hz, current_frames_per_second
    left: HandSample
    right: HandSample

    def hand(self, side: str) -> HandSample:
        return self.left if side == 'left' else self.right


@dataclass
class Session:
    frames: List[Frame]
    mode_events: List[Tuple[float, str]]          # (t s, /system_mode string)
    segments: List[Segment]                       # arm-hand plan
    gesture_windows: List[Tuple[float, float, str]]   # gesture hand (t_in, t_out, shape)
    targets: Dict[str, np.ndarray]                # planned base_link tool0 poses (4x4) by name
    mapping: HandMapping
    scene: Scene
    params: 'PlanParams'
    seed: int
    duration: float

    def arm(self) -> List[HandSample]:
        return [f.hand(self.params.arm_hand) for f in self.frames]

    def times(self) -> np.ndarray:
        return np.array([f.t for f in self.frames])


# ------------------------------------------------------------------------------ inverse mapping
def unity_delta_from_base(mapping: HandMapping, d_base) -> np.ndarray:
    """Palm displacement in Unity that the mapping turns into the base_link displacement d_base
    (inverse of hand_mapping: d_base = scale * M d_unity, M orthonormal)."""
    M = np.asarray(mapping.unity_to_base, dtype=float)
    return M.T @ (np.asarray(d_base, dtype=float) / mapping.scale)


def unity_rotation_from_base(mapping: HandMapping, R_base) -> np.ndarray:
    """Numeric Unity rotation that the mapping turns into the base_link rotation R_base
    (palm vectors v_u rotate as M^T R_base M v_u; a proper rotation for det(M) = +-1)."""
    M = np.asarray(mapping.unity_to_base, dtype=float)
    return M.T @ np.asarray(R_base, dtype=float) @ M


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def grasp_rotation(yaw: float) -> np.ndarray:
    """tool0 orientation in base_link for a level side grasp: z horizontal at `yaw`, y up,
    x = y cross z (horizontal), so the 3F fingers (closing along tool0 x) close horizontally."""
    z = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    y = np.array([0.0, 0.0, 1.0])
    x = np.cross(y, z)
    return np.column_stack((x, y, z))


# Envelope of the open 3F in tool0 [m], from the finger links in the ur5_sim world (their
# world-aligned boxes reach 0.235 m along z and +-0.12 m along x; the links themselves ~0.22 and
# +-0.10): fingertips up to 0.22 m out along z, +-0.10 m along x, +-0.08 m along y
GRIPPER_ENVELOPE = np.array([[x, y, z] for x in (-0.10, -0.05, 0.0, 0.05, 0.10) for y in (-0.08, 0.0, 0.08)
                             for z in (0.0, 0.055, 0.11, 0.165, 0.22)])


def gripper_clearance(T, scene: Scene) -> float:
    """Smallest horizontal distance [m] from the open gripper's envelope (points below the
    canister top + 1 cm) to the canister surface; +inf if no point is that low."""
    pts = (T[:3, :3] @ GRIPPER_ENVELOPE.T).T + T[:3, 3]
    low = pts[:, 2] < scene.table_top_z + scene.canister_height + 0.01
    if not low.any():
        return float('inf')
    d = np.linalg.norm(pts[low, :2] - np.asarray(scene.canister_xy), axis=1) - scene.canister_radius
    return float(d.min())


def path_clear(R, waypoints, scene: Scene, margin: float = 0.015, steps: int = 25) -> bool:
    """True if tool0 moving along the polyline `waypoints` with orientation R keeps the open
    gripper `margin` m away from the canister."""
    for a, b in zip(waypoints, waypoints[1:]):
        for s in np.linspace(0.0, 1.0, steps):
            if gripper_clearance(_pose(R, a + s * (b - a)), scene) < margin:
                return False
    return True


def joint_limited_duration(Ta, Tb, q_ref, qd_budget, samples: int = 12) -> Tuple[float, np.ndarray]:
    """Shortest minimum-jerk duration [s] of the straight tool0 move Ta -> Tb (position lerp,
    rotation geodesic) whose peak joint speeds stay within qd_budget [rad/s]; and q at Tb.
    Peak of a minimum-jerk path parameter rate is 1.875 / T."""
    from hand_teleop_kinematics import ur5_kinematics as kin
    q = np.asarray(q_ref, dtype=float)
    rl = so3.log(Ta[:3, :3].T @ Tb[:3, :3])
    worst = 0.0
    for k in range(1, samples + 1):
        s = k / samples
        T = _pose(Ta[:3, :3] @ so3.exp(s * rl), Ta[:3, 3] + s * (Tb[:3, 3] - Ta[:3, 3]))
        r = kin.inverse_nearest(T, q)
        if r.q is None:
            return 0.0, q          # unreachable: verify() reports it
        worst = max(worst, float(np.max(np.abs(r.q - q) * samples / np.asarray(qd_budget))))
        q = r.q
    return 1.875 * worst, q


def _pose(R, p):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


# ------------------------------------------------------------------------------------- planner
class _Builder:
    def __init__(self, state: HandState):
        self.t = 0.0
        self.state = state
        self.segments: List[Segment] = []

    def add(self, dur, phase, palm=None, rot=None, grab=None, shape=None, driving=False):
        a = self.state
        b = HandState(a.palm.copy() if palm is None else np.asarray(palm, dtype=float),
                      a.rot.copy() if rot is None else np.asarray(rot, dtype=float),
                      a.grab if grab is None else float(grab),
                      a.shape if shape is None else shape)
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


GESTURE_IN = 0.45     # s, gesture hand rises into view and forms the shape
GESTURE_OUT = 0.4     # s, gesture hand drops out of view


def plan_session(scene: Scene, seed: int, mapping: Optional[HandMapping] = None,
                 params: Optional[PlanParams] = None,
                 forward: Optional[Callable] = None) -> Session:
    """Plan the whole pick-and-place hand session (deterministic for seed, scene, params)."""
    if forward is None:
        from hand_teleop_kinematics.ur5_kinematics import forward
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
        if all(gripper_clearance(_pose(R0 @ so3.exp(f * rot_log), p_c), scene) >= 0.02
               for f in np.linspace(0.0, 1.0, 15)):
            standoff = float(cand)
            break
    p_pre = p_grasp - standoff * zg
    place = np.array([scene.place_xy[0], scene.place_xy[1], c[2] + P.place_drop])
    # the wrist turns during the carry so the gripper meets the place target as it met the
    # canister (same yaw relative to the radial direction): keeps the arm well-conditioned
    d_yaw = math.atan2(place[1], place[0]) - radial if P.carry_turn else 0.0
    d_yaw = (d_yaw + math.pi) % (2 * math.pi) - math.pi
    Rp = _rz(d_yaw) @ Rg
    zp = Rp[:, 2]
    lift = np.array([0.0, 0.0, P.lift_height])
    p_lift = p_grasp + lift
    held = P.held_offset * zp + P.held_lateral * Rp[:, 0]     # tool0 -> held canister axis
    p_carry = place - held + lift
    p_place = place - held
    p_back = p_place - P.retreat * zp
    p_retreat = p_back + np.array([0.0, 0.0, P.retreat_up])
    targets = {'start': T0, 'pre_grasp': _pose(R0, p_pre), 'pre_grasp_rotated': _pose(Rg, p_pre),
               'grasp': _pose(Rg, p_grasp), 'lifted': _pose(Rg, p_lift),
               'carried': _pose(Rp, p_carry), 'placed': _pose(Rp, p_place),
               'backed_off': _pose(Rp, p_back), 'retreated': _pose(Rp, p_retreat)}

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
            b.add(0.25, phase, grab=P.relaxed_grab, shape='relaxed')   # open first ...
            b.add(0.4, phase, rot=I)                                     # ... then turn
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
        t_joint, q_now = joint_limited_duration(_pose(R0, ee), _pose(R0, ee_next), q_now, qd_budget)
        ee = ee_next
        start = home - 0.5 * d + rng.normal(0.0, 0.01, 3)
        dist = np.linalg.norm(start - b.state.palm)
        b.add(mj_duration(dist, P.return_peak_speed, 0.5), 'position_hand' if k == 0 else f'reanchor_{k}',
              palm=start)
        b.add(0.2 + 0.1 * rng.uniform(), f'reach_{k}')
        b.add(0.25, f'reach_{k}', grab=P.fist_grab, shape='fist')
        b.add(0.15, f'reach_{k}', driving=True)
        b.add(max(t_joint, mj_duration(np.linalg.norm(d), palm_speed(P.reach_peak_speed))), f'reach_{k}',
              palm=start + d, driving=True)
        b.add(P.stroke_settle, f'reach_{k}', driving=True)   # filters settle before the clutch opens
        b.add(0.25, f'reach_{k}', grab=P.relaxed_grab, shape='relaxed')

    # manipulating stretch (no clutch): centre its hand path on the home point
    R_rot_u = unity_rotation_from_base(mapping, Rg @ R0.T)
    legs = [('approach', p_grasp - p_pre, palm_speed(P.fine_peak_speed)),
            ('lift', lift, palm_speed(P.carry_peak_speed)),
            ('carry', p_carry - p_lift, palm_speed(P.carry_peak_speed)),
            ('lower', p_place - p_carry, palm_speed(P.fine_peak_speed)),
            ('retreat', p_back - p_place, palm_speed(P.carry_peak_speed)),
            ('retreat_up', p_retreat - p_back, palm_speed(P.carry_peak_speed))]
    R_carry_u = unity_rotation_from_base(mapping, _rz(d_yaw))
    rel = [np.zeros(3)]
    for _, d, _ in legs:
        rel.append(rel[-1] + unity_delta_from_base(mapping, d))
    rel = np.array(rel)
    m_start = home - 0.5 * (rel.min(axis=0) + rel.max(axis=0))
    dist = np.linalg.norm(m_start - b.state.palm)
    b.add(mj_duration(dist, P.return_peak_speed, 0.6), 'position_hand', palm=m_start)
    b.add(0.3, 'position_hand')
    if two_hands:   # flat arm hand before the mode switch: the gripper must stay open
        b.add(0.35, 'position_hand', grab=P.open_grab, shape='open')
        b.add(0.2, 'position_hand')
    # all fingers stretched -> manipulating/grasping
    gesture('open', MANIPULATING, 'gesture_manipulating', True)

    angle = float(np.linalg.norm(so3.log(R_rot_u)))
    t_joint, q_now = joint_limited_duration(_pose(R0, p_pre), _pose(Rg, p_pre), q_now, qd_budget)
    b.add(max(0.8, t_joint, 1.875 * angle / P.rotate_rate), 'wrist_rotate', rot=R_rot_u, driving=True)
    b.add(0.3, 'wrist_rotate', driving=True)
    palm = b.state.palm.copy()
    T_ee = _pose(Rg, p_pre)
    for phase, d, speed in legs:
        du = unity_delta_from_base(mapping, d)
        T_next = _pose(_rz(d_yaw) @ T_ee[:3, :3] if phase == 'carry' else T_ee[:3, :3], T_ee[:3, 3] + d)
        t_joint, q_now = joint_limited_duration(T_ee, T_next, q_now, qd_budget)
        T_ee = T_next
        if phase == 'lift':     # close the hand first: grab ramp -> gripper closes
            b.add(0.4, 'grasp', driving=True)
            b.add(1.0, 'grasp', grab=P.fist_grab, shape='fist', driving=True)
            b.add(0.8, 'grasp', driving=True)
        if phase == 'retreat':
            b.add(0.4, 'release', driving=True)
            b.add(0.8, 'release', grab=P.open_grab, shape='open', driving=True)
            b.add(P.release_wait, 'release', driving=True)   # fingers open before moving away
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

    frames = _sample(b.segments, windows, withdraw_t, duration, P, rng)
    return Session(frames, mode_events, b.segments, windows, targets, mapping, scene, P, seed,
                   duration)


# -------------------------------------------------------------------------------------- sampling
def _segment_at(segments, t, hint=0):
    i = hint
    while i + 1 < len(segments) and t >= segments[i + 1].t0:
        i += 1
    return i


def _eval(seg: Segment, t):
    """Smooth palm position, velocity, rotation, grab and shape at time t inside seg."""
    s = (t - seg.t0) / seg.dur if seg.dur > 0 else 1.0
    s = min(1.0, max(0.0, s))
    m = min_jerk(s)
    mr = min_jerk_rate(s) / seg.dur if seg.dur > 0 else 0.0
    palm = seg.a.palm + m * (seg.b.palm - seg.a.palm)
    vel = mr * (seg.b.palm - seg.a.palm)
    rot = seg.a.rot @ so3.exp(m * seg.rot_log)
    grab = seg.a.grab + m * (seg.b.grab - seg.a.grab)
    shape = seg.b.shape if s >= 0.5 else seg.a.shape
    return palm, vel, rot, grab, shape


def _gesture_eval(window, t, P: PlanParams):
    """Gesture hand inside its window: rises GESTURE_IN s from 15 cm below while forming the
    shape, holds, drops out of view keeping the shape."""
    t_in, t_out, shape = window
    home = np.array([abs(P.gesture_palm_home[0]) * (1.0 if P.gesture_hand == 'right' else -1.0),
                     P.gesture_palm_home[1], P.gesture_palm_home[2]])
    low = home - np.array([0.0, 0.15, 0.0])
    target_rot = R_THUMBS_UP if shape == 'thumbs_up' else np.eye(3)
    if P.gesture_hand == 'left' and shape == 'thumbs_up':
        target_rot = R_THUMBS_UP.T          # mirror: a left palm faces +x
    target_grab = P.thumbs_grab if shape == 'thumbs_up' else P.open_grab
    hold_end = t_out - GESTURE_OUT
    if t < t_in + GESTURE_IN:
        s = (t - t_in) / GESTURE_IN
        m, mr = min_jerk(s), min_jerk_rate(s) / GESTURE_IN
        palm, vel = low + m * (home - low), mr * (home - low)
        rot = so3.exp(m * so3.log(target_rot))
        grab = P.relaxed_grab + m * (target_grab - P.relaxed_grab)
        cur = shape if s >= 0.5 else 'relaxed'
    elif t < hold_end:
        palm, vel, rot, grab, cur = home, np.zeros(3), target_rot, target_grab, shape
    else:
        s = (t - hold_end) / GESTURE_OUT
        m, mr = min_jerk(s), min_jerk_rate(s) / GESTURE_OUT
        palm, vel = home + m * (low - home), mr * (low - home)
        rot, grab, cur = target_rot, target_grab, shape
    return palm, vel, rot, grab, cur


SHAPE_FIELDS = {  # pinch_strength, sphere_radius [m], palm_width [m]
    'open': (0.0, 0.11, 0.085),
    'relaxed': (0.15, 0.075, 0.083),
    'fist': (0.35, 0.045, 0.080),
    'thumbs_up': (0.05, 0.05, 0.080),
}


class _Noise:
    """Tremor + Leap noise of one hand (own random stream)."""

    def __init__(self, rng, P: PlanParams, nt=3):
        self.rng, self.P = rng, P
        self.f = rng.uniform(*P.tremor_freq, (3, nt))
        self.ph = rng.uniform(0, 2 * math.pi, (3, nt))
        self.amp = rng.uniform(*P.tremor_amp, (3, nt)) / math.sqrt(nt)
        self.env_f = rng.uniform(0.1, 0.3, 3)
        self.env_ph = rng.uniform(0, 2 * math.pi, 3)

    def sample(self, t, palm, vel, rot, grab, shape, hand_id, visible, phase) -> HandSample:
        P, rng = self.P, self.rng
        env = 0.75 + 0.25 * np.sin(2 * math.pi * self.env_f * t + self.env_ph)
        w = 2 * math.pi * self.f
        trem = env * np.sum(self.amp * np.sin(w * t + self.ph), axis=1)
        trem_v = env * np.sum(self.amp * w * np.cos(w * t + self.ph), axis=1)
        R = so3.exp(rng.normal(0.0, P.angle_noise, 3)) @ rot
        g = float(np.clip(grab + rng.normal(0.0, P.grab_noise), 0.0, 0.995))
        if shape == 'fist' and grab >= P.fist_grab - 1e-9:
            g = max(g, CLUTCH_GRAB + 0.03)       # a held fist never flickers below the clutch
        pinch, sph, width = SHAPE_FIELDS[shape]
        return HandSample(
            is_present=True,
            palm_center=palm + trem + rng.normal(0.0, P.position_noise, 3),
            palm_velocity=vel + trem_v + rng.normal(0.0, P.velocity_noise, 3),
            palm_normal=R @ N_DOWN, palm_direction=R @ D_FWD, grab_strength=g,
            pinch_strength=float(np.clip(pinch + rng.normal(0, 0.01), 0, 1)),
            sphere_radius=float(sph + rng.normal(0, 0.001)), palm_width=width,
            time_visible=float(t - visible), hand_id=hand_id, phase=phase)


def _sample(segments, windows, withdraw_t, duration, P: PlanParams, rng) -> List[Frame]:
    times = []
    t = 0.0
    dt0 = 1.0 / P.rate_hz
    while t < duration:
        times.append(t)
        t += float(np.clip(dt0 + rng.normal(0.0, P.rate_jitter), 1.0 / 125.0, 1.0 / 95.0))

    # drop-outs of the arm hand inside non-driving, non-fist segments long enough
    busy = [(a - 0.1, b_ + 0.1) for a, b_, _ in windows]
    eligible = [s for s in segments if not s.driving and s.t0 + s.dur < withdraw_t
                and s.dur > P.dropout_s[1] + 0.2 and 'fist' not in (s.a.shape, s.b.shape)
                and not s.phase.startswith('gesture')
                and not any(a < s.t0 + s.dur and s.t0 < b_ for a, b_ in busy)]
    drops = []
    if eligible and P.n_dropouts > 0:
        idx = rng.choice(len(eligible), size=min(P.n_dropouts, len(eligible)), replace=False)
        for i in sorted(idx):
            s = eligible[i]
            L = rng.uniform(*P.dropout_s)
            a = s.t0 + 0.1 + rng.uniform(0, s.dur - L - 0.2)
            drops.append((a, a + L))

    arm_noise = _Noise(np.random.default_rng(rng.integers(1 << 62)), P)
    gest_noise = _Noise(np.random.default_rng(rng.integers(1 << 62)), P)
    two_hands = P.arm_hand != P.gesture_hand
    frames = []
    hint = 0
    hand_id = 1
    next_id = 2
    visible_since = 0.0
    was_present = True
    prev_t = None
    fps = P.rate_hz
    for i, t in enumerate(times):
        if prev_t is not None:
            fps = 0.8 * fps + 0.2 / (t - prev_t)
        prev_t = t
        hint = _segment_at(segments, t, hint)
        seg = segments[hint]
        present = t < withdraw_t and not any(a <= t < b_ for a, b_ in drops)
        if present:
            if not was_present:       # Leap gives a reacquired hand a new id
                hand_id, next_id = next_id, next_id + 1
                visible_since = t
            arm = arm_noise.sample(t, *_eval(seg, t), hand_id, visible_since, seg.phase)
        else:
            arm = replace(ABSENT, phase=seg.phase)
        was_present = present
        gest = ABSENT
        if two_hands:
            for w in windows:
                if w[0] <= t < w[1]:
                    gid = 1000 + windows.index(w)
                    gest = gest_noise.sample(t, *_gesture_eval(w, t, P), gid, w[0], 'gesture')
        left, right = (arm, gest) if P.arm_hand == 'left' else (gest, arm)
        frames.append(Frame(float(t), i + 1000, float(fps), left, right))
    return frames


# --------------------------------------------------------------------------------- ideal replay
@dataclass
class ReplayResult:
    poses: np.ndarray              # (N, 4, 4) tool0 in base_link after each frame
    times: np.ndarray              # (N,) s
    modes: List[str]
    gripper_cmd: np.ndarray        # (N,) rPRA 0..255 commanded by Algorithm 3
    clutched: np.ndarray           # (N,) bool, the reaching clutch engaged


def _mapped(sample: HandSample, side: str, mapping: HandMapping):
    from hand_teleop_control.hand_mapping import HandSample as MapSample, map_hand
    return map_hand(MapSample(side, True, sample.grab_strength, sample.pinch_strength,
                              sample.palm_center, sample.palm_normal, sample.palm_direction),
                    mapping)


def replay_ideal(session: Session, T0: Optional[np.ndarray] = None, c1: float = CLUTCH_GRAB,
                 c1_release: float = 0.85) -> ReplayResult:
    """Integrate the arm hand through ideal Algorithms 1-3 (no lag, no limits).

    Reaching: p += scale M dp while the clutch is engaged (grab >= c1, released below c1_release;
    the first frame after engaging only re-anchors). Manipulating: p += scale M dp and
    E = (H_k H_{k-1}^-1) E. No delta across a drop-out. Grasping: rPRA = f_P(grab)
    (0 below 0.1, linear to 255 at 1); an absent hand keeps the last command.
    """
    side = session.params.arm_hand
    T = np.array(T0 if T0 is not None else session.targets['start'], dtype=float)
    events = sorted(session.mode_events)
    ei, mode = 0, ''
    prev = None
    engaged = False
    poses, times, modes, grip, clutch = [], [], [], [], []
    last_grip = 0.0
    for f in session.frames:
        while ei < len(events) and events[ei][0] <= f.t:
            if events[ei][1] != mode:
                prev = None
            mode = events[ei][1]
            ei += 1
        s = f.hand(side)
        if not s.is_present:
            prev, engaged = None, False
        else:
            mh = _mapped(s, side, session.mapping)
            if mode == REACHING:
                now = mh.grab_strength >= (c1_release if engaged else c1)
                if now and not engaged:
                    prev = None
                engaged = now
            else:
                engaged = mode == MANIPULATING
            if prev is not None and engaged:
                T[:3, 3] += mh.position - prev.position
                if mode == MANIPULATING:
                    T[:3, :3] = (mh.rotation @ prev.rotation.T) @ T[:3, :3]
            prev = mh if engaged else None
            if mode == MANIPULATING:
                g = mh.grab_strength
                last_grip = 0.0 if g < GRIP_GRAB else 255.0 * (g - GRIP_GRAB) / (1.0 - GRIP_GRAB)
        poses.append(T.copy())
        times.append(f.t)
        modes.append(mode)
        grip.append(last_grip)
        clutch.append(engaged and mode == REACHING)
    return ReplayResult(np.array(poses), np.array(times), modes, np.array(grip), np.array(clutch))


def classify_gestures(session: Session, cfg=None) -> List[Tuple[float, str]]:
    """Mode changes the ROS-side classifier (gestures.GestureClassifier) selects from the
    gesture hand of the session: [(t, mode)]."""
    from hand_teleop_control.gestures import GestureClassifier, GestureConfig
    from hand_teleop_control.hand_mapping import InvalidHand
    clf = GestureClassifier(cfg or GestureConfig())
    side = session.params.gesture_hand
    out = []
    for f in session.frames:
        s = f.hand(side)
        mh = None
        if s.is_present:
            try:
                mh = _mapped(s, side, session.mapping)
            except InvalidHand:
                mh = None
        m = clf.update(mh, f.t)
        if m is not None:
            out.append((f.t, m))
    return out


def first_index(session: Session, phase: str) -> Optional[int]:
    side = session.params.arm_hand
    return next((i for i, f in enumerate(session.frames) if f.hand(side).phase == phase), None)


def verify(session: Session, every: int = 10, table_clearance: float = 0.06,
           closed_loop: bool = True, closed_loop_tolerance: float = 0.008,
           configs: Optional[dict] = None) -> List[str]:
    """Problems of a planned session (empty list = fine): the ideal replay must reach the
    planned grasp (< 5 mm, < 1 deg), every replayed pose must have an IK solution near the
    previous one (checked every `every` frames), the open gripper must keep 5 mm from the canister
    before the approach (gripper_clearance), tool0 must stay `table_clearance` m above the
    table top (3F palm half-height 0.055 m), the classifier must select the same modes as
    the /system_mode events, in the same order, and (closed_loop) the project's control laws
    on an ideal arm (replay_control_laws) must bring tool0 within closed_loop_tolerance [m]
    (and 4 deg) of the planned grasp and 1.5 x that of the planned place pose."""
    from hand_teleop_kinematics import ur5_kinematics as kin
    problems = []
    rr = replay_ideal(session)
    i_grasp = first_index(session, 'grasp')
    if i_grasp is None:
        return ['no grasp phase']
    T_grasp = session.targets['grasp']
    Tg = rr.poses[i_grasp]
    err = np.linalg.norm(Tg[:3, 3] - T_grasp[:3, 3])
    ang = so3.angle_between(Tg[:3, :3], T_grasp[:3, :3])
    if err > 0.005:
        problems.append(f'grasp position error {err * 1000:.1f} mm')
    if ang > math.radians(1.0):
        problems.append(f'grasp orientation error {math.degrees(ang):.2f} deg')
    i_app = first_index(session, 'approach')
    for i in range(0, i_app if i_app is not None else 0, every):
        c = gripper_clearance(rr.poses[i], session.scene)
        if c < 0.005:
            problems.append(f't={rr.times[i]:.2f} s ({session.frames[i].hand(session.params.arm_hand).phase}): '
                            f'open gripper {c * 1000:.0f} mm from the canister before the approach')
            break
    q = np.array(session.scene.q0, dtype=float)
    for i in range(0, len(rr.poses), every):
        r = kin.inverse_nearest(rr.poses[i], q)
        if r.status != kin.OK:
            problems.append(f't={rr.times[i]:.2f} s ({session.frames[i].hand(session.params.arm_hand).phase}): '
                            f'IK {r.status}')
            break
        if np.max(np.abs(r.q - q)) > 0.5:
            problems.append(f't={rr.times[i]:.2f} s: IK branch jump')
            break
        q = r.q
        if rr.poses[i][2, 3] - table_clearance < session.scene.table_top_z:
            problems.append(f't={rr.times[i]:.2f} s: tool0 {rr.poses[i][2, 3]:.3f} m too close to the table')
            break
    modes = [m for _, m in classify_gestures(session)]
    want = [m for _, m in sorted(session.mode_events)]
    if modes != want:
        problems.append(f'gesture classifier selects {modes}, /system_mode events are {want}')
    if closed_loop and not problems:
        cl = replay_control_laws(session, configs)
        for name, phase, tol in (('grasp', 'grasp', closed_loop_tolerance),
                                 ('placed', 'release', 1.5 * closed_loop_tolerance)):
            i = first_index(session, phase)
            j = min(int(np.searchsorted(cl.times, session.frames[i].t)), len(cl.times) - 1)
            T, G = cl.poses[j], session.targets[name]
            err = float(np.linalg.norm(T[:3, 3] - G[:3, 3]))
            ang = math.degrees(so3.angle_between(T[:3, :3], G[:3, :3]))
            if err > tol or ang > 4.0:
                problems.append(f'control laws miss the {name} pose by {err * 1000:.1f} mm, {ang:.2f} deg')
    return problems


# ------------------------------------------------------------------- replay through control_laws
def load_control_configs(config_dir=None) -> dict:
    """{law: (ArmConfig, HandMapping, (pos, rot) OneEuroParams, hand side)} from the control nodes'
    YAMLs, config/arm.yaml then reaching.yaml / manipulating.yaml (default: hand_teleop_control/config
    next to this package; the declared defaults, which equal the shipped files, for files absent)."""
    from hand_teleop_control import control_params as cp
    from hand_teleop_common.params import validate
    if config_dir is None:
        from hand_teleop_common.paths import package_dir
        config_dir = str(package_dir('hand_teleop_control') / 'config')
    out = {}
    for law in (REACHING, MANIPULATING):
        ns = validate(cp.arm_param_specs(law), cp.arm_yaml(law, config_dir))
        out[law] = (cp.arm_config_from(ns, law), cp.mapping_from(ns, ns.motion_scale),
                    cp.filter_params_from(ns), ns.hand)
    return out


@dataclass
class ClosedLoopResult:
    times: np.ndarray              # (N,) s, control ticks
    q: np.ndarray                  # (N, 6) rad
    poses: np.ndarray              # (N, 4, 4) tool0 in base_link
    events: Dict[str, int]


def replay_control_laws(session: Session, configs: Optional[dict] = None,
                        dt: float = 0.008) -> ClosedLoopResult:
    """Drive the project's ArmControllers (reaching + manipulating, with their One-Euro filters,
    limits and clutch) with the session's frames at their times, on an ideal velocity-controlled
    arm (q integrates the last command; the regulator's repeat is the held command). Shows that
    the real control law, not just the ideal Algorithms, does the planned motion. The session's
    mapping and arm hand replace those of the configs (the nodes are set up for the session)."""
    from hand_teleop_control.control_laws import ArmController
    from hand_teleop_control.filters import OneEuroPosition, OneEuroRotation
    from hand_teleop_control.hand_mapping import HandSample as MapSample, InvalidHand, MappedHand, map_hand
    configs = configs or load_control_configs()
    ctrls = {}
    # the nodes are assumed configured for this session: its mapping and its arm hand
    for law, (cfg, _mapping, (fpp, frp), _side) in configs.items():
        ctrls[law] = (ArmController(cfg), session.mapping, OneEuroPosition(fpp), OneEuroRotation(frp),
                      session.params.arm_hand)
    q = np.array(session.scene.q0, dtype=float)
    qd = np.zeros(6)
    events = sorted(session.mode_events)
    ei, mode = 0, ''
    frames = session.frames
    fi = 0
    t = 0.0
    ts, qs, poses = [], [], []
    counts: Dict[str, int] = {}
    # event loop like arm_node: compute at once when a hand frame arrives, else every dt
    next_tick = 0.0
    next_log = 0.0
    while t < session.duration:
        t_frame = frames[fi].t if fi < len(frames) else float('inf')
        t_new = min(t_frame, next_tick)
        while next_log <= t_new:          # record the arm every dt (q integrates qd exactly)
            ts.append(next_log)
            qs.append(q + qd * (next_log - t))
            next_log += dt
        q = q + qd * (t_new - t)
        t = t_new
        if t_frame <= next_tick:
            f = frames[fi]
            fi += 1
            for law, (ctrl, mapping, fp, fr, side) in ctrls.items():
                h = f.hand(side)
                if not h.is_present:
                    fp.reset()
                    fr.reset()
                    ctrl.hand_frame(None, t, 'hand not present')
                    continue
                try:
                    mh = map_hand(MapSample(side, True, h.grab_strength, h.pinch_strength, h.palm_center,
                                            h.palm_normal, h.palm_direction, stamp=f.t), mapping)
                except InvalidHand as e:
                    ctrl.hand_frame(None, t, str(e))
                    continue
                R = fr(mh.rotation, f.t)
                H = R.copy()
                if side == 'right':
                    H[:, 2] = -H[:, 2]
                ctrl.hand_frame(MappedHand(side, fp(mh.position, f.t), H, R, mh.grab_strength,
                                           mh.pinch_strength, f.t), t)
        while ei < len(events) and events[ei][0] <= t:
            mode = events[ei][1]
            ei += 1
        cmd_qd = None
        for law, (ctrl, *_rest) in ctrls.items():
            cmd = ctrl.step(t, mode, q, t, qd)
            if cmd is not None:
                cmd_qd = cmd.velocities
                for e in cmd.events:
                    counts[e] = counts.get(e, 0) + 1
        if cmd_qd is not None:
            qd = np.asarray(cmd_qd, dtype=float)
        next_tick = t + dt
    from hand_teleop_kinematics import ur5_kinematics as kin
    qs = np.array(qs)
    return ClosedLoopResult(np.array(ts), qs, np.array([kin.forward(x) for x in qs]), counts)
