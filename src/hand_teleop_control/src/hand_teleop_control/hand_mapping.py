"""Human_Orion hand (Unity world frame) -> hand pose in the robot `base_link` frame (no ROS import).

Input frame ("Unity", as the original Unity/ROS# publisher fills Human_Orion): Unity world,
LEFT-handed, x right, y up, z forward (the way the operator faces), metres. Output frame:
REP-103 `base_link` of the UR5 (right-handed, x forward, y left, z up).

One configurable 3x3 matrix M maps Unity vectors to base_link vectors, v_base = M @ v_unity,
and a motion scale multiplies positions. Because Unity is left-handed and base_link
right-handed, a physically proper mapping has det(M) = -1 (a numeric reflection); M must be
orthonormal. The default is ROS#'s Unity2Ros convention, (x, y, z)_unity -> (z, -x, y):

    base_link +x = Unity +z (operator's forward),  +y = Unity -x (operator's left),  +z = Unity +y (up)

i.e. the operator is assumed to stand behind the robot base looking along base_link +x:
moving the hand away from the body moves the gripper away from the base (+x), raising it
raises the gripper, moving it left moves the gripper to the operator's left. The authors'
later code used (x, y, z) -> (x, z, y) instead; set `unity_to_base` to change the convention.

Hand orientation as in the paper (Algorithm 2), built in base_link after mapping:
    H = [palm_normal, palm_direction, thumb_direction]  (columns)
    thumb_direction = normal x direction for the left hand, direction x normal (mirror) for the right.
H is re-orthonormalised (Gram-Schmidt, direction kept exactly). For the right hand det(H) = -1;
`rotation` is always the proper rotation [n, d, n x d], and H_k H_{k-1}^-1 equals
rotation_k rotation_{k-1}^T for both hands, so the control law can use either.
"""

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

# ROS# Unity2Ros: (x, y, z) -> (z, -x, y), row-major.
UNITY2ROS = (0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
# Swap y and z, as the authors' later ROS code did.
UNITY_SWAP_YZ = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0)


class InvalidHand(ValueError):
    """A hand sample that must not be used for control; str(e) is the reason."""


@dataclass
class HandSample:
    """One hand from a Human_Orion message, plain numbers, Unity world frame (m, m/s)."""

    side: str  # 'left' or 'right'
    is_present: bool
    grab_strength: float  # 0 open .. 1 fist
    pinch_strength: float  # 0 .. 1
    palm_position: np.ndarray  # (3,) m, Unity frame
    palm_normal: np.ndarray  # (3,) unit, Unity frame
    palm_direction: np.ndarray  # (3,) unit, Unity frame, palm -> fingers
    palm_velocity: Optional[np.ndarray] = None  # (3,) m/s, Unity frame, None if not sent
    palm_width: float = 0.0  # m
    sphere_radius: float = 0.0  # m
    confidence: float = 0.0  # 0..1
    time_visible: float = 0.0  # s
    hand_id: int = 0
    stamp: float = 0.0  # s, header stamp of the hand (0 if unset)


def _vec3(v):
    return np.array([float(v.x), float(v.y), float(v.z)])


def _floats(seq, n):
    vals = [float(x) for x in seq]
    return np.array(vals) if len(vals) == n else None


def from_msg(hand_msg, side: str, stamp: Optional[float] = None) -> HandSample:
    """HandSample from a hand_teleop_msgs/Hand_Orion (duck-typed; no rospy needed).

    `stamp` overrides the hand header stamp (s); Unity fills the outer Human_Orion header.
    """
    if stamp is None:
        st = hand_msg.header.stamp
        stamp = float(st.secs) + 1e-9 * float(st.nsecs)
    return HandSample(
        side=side,
        is_present=bool(hand_msg.is_present),
        grab_strength=float(hand_msg.grab_strength),
        pinch_strength=float(hand_msg.pinch_strength),
        palm_position=_vec3(hand_msg.palm_center),
        palm_normal=_vec3(hand_msg.palm_normal),
        palm_direction=_vec3(hand_msg.palm_direction),
        palm_velocity=_floats(hand_msg.palm_velocity, 3),
        palm_width=float(hand_msg.palm_width),
        sphere_radius=float(hand_msg.sphere_radius),
        confidence=float(hand_msg.confidence),
        time_visible=float(hand_msg.time_visible),
        hand_id=int(hand_msg.lmc_hand_id),
        stamp=stamp,
    )


def hand_of(human_msg, side: str):
    """The Hand_Orion of `side` ('left'/'right') in a Human_Orion message."""
    if side == 'left':
        return human_msg.left_hand
    if side == 'right':
        return human_msg.right_hand
    raise ValueError(f'side must be left or right, got {side!r}')


def check_unity_to_base(m: Sequence[float]) -> Optional[str]:
    """Error text if `m` (9 floats, row-major) is not an orthonormal matrix with det -1."""
    try:
        M = np.asarray(m, dtype=float).reshape(3, 3)
    except (ValueError, TypeError):
        return 'must be 9 numbers (row-major 3x3)'
    if not np.all(np.isfinite(M)):
        return 'must be finite'
    if np.max(np.abs(M @ M.T - np.eye(3))) > 1e-6:
        return 'must be orthonormal (M M^T = I)'
    if np.linalg.det(M) > 0:
        return (
            'must have det -1: Unity is left-handed and base_link right-handed, '
            'det +1 would mirror the operator\'s motion'
        )
    return None


@dataclass(frozen=True)
class HandMapping:
    """Unity world -> base_link: v_base = unity_to_base @ v_unity; positions also * scale."""

    unity_to_base: np.ndarray = field(default_factory=lambda: np.array(UNITY2ROS).reshape(3, 3))
    scale: float = 1.0  # motion scale, robot m per hand m
    unit_tolerance: float = 0.05  # accepted | |v| - 1 | for palm normal / direction
    orthogonality_tolerance: float = 0.2  # accepted |normal . direction| (cos of angle)

    @staticmethod
    def from_params(
        matrix: Sequence[float], scale: float, unit_tolerance: float = 0.05, orthogonality_tolerance: float = 0.2
    ) -> 'HandMapping':
        err = check_unity_to_base(matrix)
        if err:
            raise ValueError(f'unity_to_base {err}')
        if not (math.isfinite(scale) and scale > 0):
            raise ValueError('scale must be > 0')
        return HandMapping(
            np.asarray(matrix, dtype=float).reshape(3, 3),
            float(scale),
            float(unit_tolerance),
            float(orthogonality_tolerance),
        )


@dataclass
class MappedHand:
    """A validated hand in base_link."""

    side: str
    position: np.ndarray  # (3,) m, base_link, already multiplied by the motion scale
    H: np.ndarray  # 3x3, columns [normal, direction, thumb] as in the paper
    rotation: np.ndarray  # 3x3 proper rotation [normal, direction, normal x direction]
    grab_strength: float  # clipped to 0..1
    pinch_strength: float  # clipped to 0..1
    stamp: float  # s, from the sample

    @property
    def thumb_direction(self) -> np.ndarray:
        return self.H[:, 2]


def _finite3(name, v):
    """v as 3 Python floats, or InvalidHand."""
    try:
        x, y, z = (float(c) for c in v)
    except (TypeError, ValueError):
        raise InvalidHand(f'{name} is not a 3-vector') from None
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise InvalidHand(f'{name} is not finite: {[x, y, z]}')
    return x, y, z


def _mapped_unit(name, M, v, tol):
    """M @ v normalised (floats), after checking that |v| is 1 within tol."""
    x, y, z = v
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-6:
        raise InvalidHand(f'{name} is zero')
    if abs(n - 1.0) > tol:
        raise InvalidHand(f'{name} is not a unit vector (norm {n:.3f})')
    return (
        (M[0][0] * x + M[0][1] * y + M[0][2] * z) / n,
        (M[1][0] * x + M[1][1] * y + M[1][2] * z) / n,
        (M[2][0] * x + M[2][1] * y + M[2][2] * z) / n,
    )


def _strength(name, x):
    if not math.isfinite(x):
        raise InvalidHand(f'{name} is not finite')
    if x < -0.05 or x > 1.05:
        raise InvalidHand(f'{name} {x:.3f} outside 0..1')
    return min(1.0, max(0.0, x))


def map_hand(sample: HandSample, mapping: HandMapping) -> MappedHand:
    """Validate a present hand and express it in base_link; raises InvalidHand with the reason."""
    if not sample.is_present:
        raise InvalidHand('hand not present')
    if sample.side not in ('left', 'right'):
        raise InvalidHand(f'unknown hand side {sample.side!r}')
    px, py, pz = _finite3('palm position', sample.palm_position)
    grab = _strength('grab_strength', float(sample.grab_strength))
    pinch = _strength('pinch_strength', float(sample.pinch_strength))
    M = mapping.unity_to_base.tolist()  # orthonormal: norms are the same in both frames
    n0 = _finite3('palm_normal', sample.palm_normal)
    d0 = _finite3('palm_direction', sample.palm_direction)
    nx, ny, nz = _mapped_unit('palm_normal', M, n0, mapping.unit_tolerance)
    dx, dy, dz = _mapped_unit('palm_direction', M, d0, mapping.unit_tolerance)
    c = nx * dx + ny * dy + nz * dz
    if abs(c) > mapping.orthogonality_tolerance:
        raise InvalidHand(
            f'palm_normal and palm_direction are not perpendicular '
            f'(angle {math.degrees(math.acos(max(-1.0, min(1.0, c)))):.1f} deg)'
        )
    # Gram-Schmidt keeping the pointing direction exact, then the third axis by the paper's rule.
    nx, ny, nz = nx - c * dx, ny - c * dy, nz - c * dz
    k = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx * k, ny * k, nz * k
    tx, ty, tz = ny * dz - nz * dy, nz * dx - nx * dz, nx * dy - ny * dx  # normal x direction
    R = np.array([[nx, dx, tx], [ny, dy, ty], [nz, dz, tz]])
    if sample.side == 'left':
        H = R.copy()
    else:
        H = np.array([[nx, dx, -tx], [ny, dy, -ty], [nz, dz, -tz]])
    s = mapping.scale
    pos = np.array(
        [
            s * (M[0][0] * px + M[0][1] * py + M[0][2] * pz),
            s * (M[1][0] * px + M[1][1] * py + M[1][2] * pz),
            s * (M[2][0] * px + M[2][1] * py + M[2][2] * pz),
        ]
    )
    return MappedHand(sample.side, pos, H, R, grab, pinch, float(sample.stamp))


__all__ = [
    'HandSample',
    'HandMapping',
    'MappedHand',
    'InvalidHand',
    'from_msg',
    'hand_of',
    'map_hand',
    'check_unity_to_base',
    'UNITY2ROS',
    'UNITY_SWAP_YZ',
]
