"""A planned hand session (pure, no ROS): the Leap frames of both hands in the Unity world frame
(left-handed, x right, y up, z forward, m), the /system_mode events, the arm-hand plan behind them
and the planned base_link tool0 poses."""

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from hand_teleop_control.hand_mapping import HandMapping, MappedHand, map_hand
from hand_teleop_control.hand_mapping import HandSample as MappingSample
from hand_teleop_sessions.plan_params import PlanParams
from hand_teleop_sessions.scene import Scene

# Unity world axes (numeric coordinates; Unity is left-handed: x right, y up, z forward)
U_RIGHT = np.array([1.0, 0.0, 0.0])
U_UP = np.array([0.0, 1.0, 0.0])
U_FORWARD = np.array([0.0, 0.0, 1.0])


@dataclass
class HandState:
    palm: np.ndarray  # Unity m (smooth, before noise)
    rot: np.ndarray  # 3x3 numeric rotation applied to the reference palm vectors
    grab: float
    shape: str  # 'relaxed' | 'fist' | 'thumbs_up' | 'open'


@dataclass
class Segment:
    t0: float
    dur: float
    phase: str
    a: HandState
    b: HandState
    rot_log: np.ndarray  # rotation vector (Unity numeric) from a.rot to b.rot
    driving: bool  # the arm hand drives the arm in this segment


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
            is_present=True,
            lmc_hand_id=self.hand_id,
            time_visible=self.time_visible,
            confidence=1.0,
            grab_strength=self.grab_strength,
            pinch_strength=self.pinch_strength,
            palm_velocity=self.palm_velocity.tolist(),
            palm_center=self.palm_center.tolist(),
            palm_width=self.palm_width,
            sphere_radius=self.sphere_radius,
            palm_normal=self.palm_normal.tolist(),
            palm_direction=self.palm_direction.tolist(),
        )


ABSENT = HandSample(False, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, 0.0, 0.0, 0, '')


@dataclass
class Frame:
    """One Leap frame as Unity publishes it (one Human_Orion)."""

    t: float  # s since the session start
    frame_id: int  # Leap frame id
    fps: float  # Hz, current_frames_per_second
    left: HandSample
    right: HandSample

    def hand(self, side: str) -> HandSample:
        return self.left if side == 'left' else self.right


@dataclass
class Session:
    frames: List[Frame]
    mode_events: List[Tuple[float, str]]  # (t s, /system_mode string)
    segments: List[Segment]  # arm-hand plan
    gesture_windows: List[Tuple[float, float, str]]  # gesture hand (t_in, t_out, shape)
    targets: Dict[str, np.ndarray]  # planned base_link tool0 poses (4x4) by name
    mapping: HandMapping
    scene: Scene
    params: PlanParams
    seed: int
    duration: float

    def arm(self) -> List[HandSample]:
        return [f.hand(self.params.arm_hand) for f in self.frames]

    def times(self) -> np.ndarray:
        return np.array([f.t for f in self.frames])


def first_index(session: Session, phase: str) -> Optional[int]:
    """Index of the first frame whose arm hand is in `phase` (None if there is none)."""
    side = session.params.arm_hand
    return next((i for i, f in enumerate(session.frames) if f.hand(side).phase == phase), None)


def map_sample(sample: HandSample, side: str, mapping: HandMapping) -> MappedHand:
    """A present hand of the session in base_link through the control nodes' mapping (hand_mapping,
    unfiltered); raises hand_mapping.InvalidHand like the nodes' validation."""
    return map_hand(
        MappingSample(
            side,
            True,
            sample.grab_strength,
            sample.pinch_strength,
            sample.palm_center,
            sample.palm_normal,
            sample.palm_direction,
        ),
        mapping,
    )
