"""Ideal replay of a planned hand session through Algorithms 1-3 (no lag, no limits, no filters):
the tool0 pose the plan asks for after each frame (pure, no ROS)."""

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from hand_teleop_common.vocabulary import MANIPULATING, REACHING
from hand_teleop_sessions.plan_params import CLUTCH_GRAB, GRIP_GRAB
from hand_teleop_sessions.session import Session, map_sample


@dataclass
class ReplayResult:
    poses: np.ndarray  # (N, 4, 4) tool0 in base_link after each frame
    times: np.ndarray  # (N,) s
    modes: List[str]
    gripper_cmd: np.ndarray  # (N,) rPRA 0..255 commanded by Algorithm 3
    clutched: np.ndarray  # (N,) bool, the reaching clutch engaged


def replay_ideal(
    session: Session, T0: Optional[np.ndarray] = None, c1: float = CLUTCH_GRAB, c1_release: float = 0.85
) -> ReplayResult:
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
            mh = map_sample(s, side, session.mapping)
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
