"""Human-like Leap signals of a planned hand session (pure, no ROS): the smooth plan segments
sampled at a jittered ~110 Hz (100-120 Hz) with minimum-jerk profiles, physiological tremor (sums of
8-12 Hz sinusoids, sub-mm), Leap noise (white, fractions of a mm; small angular noise on the palm
vectors) and tracking drop-outs (is_present false for 50-300 ms) placed only where the arm hand does
not drive the arm (idle, re-anchoring strokes): the control nodes re-anchor after a drop-out, so a
drop-out while driving would lose motion. The gesture hand enters the Leap's view for each gesture
and leaves it afterwards.

Hand shapes for the ROS-side classifier (gestures.py: grab, pinch and the thumb-side axis of H;
Human_Orion has no finger list): thumbs-up = fist (grab ~0.95, pinch ~0.05) with the palm facing
the midline (right hand: normal along Unity -x -> base_link +y, thumb axis d x n = up);
open hand = grab ~0.02, pinch 0, palm down. sphere_radius / palm_width follow the shape.
"""

import math
from dataclasses import replace
from typing import List

import numpy as np

from hand_teleop_kinematics import so3
from hand_teleop_sessions.min_jerk import min_jerk, min_jerk_rate
from hand_teleop_sessions.plan_params import CLUTCH_GRAB, PlanParams
from hand_teleop_sessions.session import ABSENT, U_FORWARD, U_UP, Frame, HandSample, Segment

# reference palm vectors (Unity numeric): palm down, fingers forward
N_DOWN = -U_UP
D_FWD = U_FORWARD
# thumbs-up of a right hand: palm turned to face the midline (normal along Unity -x)
R_THUMBS_UP = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # -90 deg about z_u

GESTURE_IN = 0.45  # s, gesture hand rises into view and forms the shape
GESTURE_OUT = 0.4  # s, gesture hand drops out of view


def segment_at(segments, t, hint=0):
    """Index of the segment holding time t (searching forward from `hint`)."""
    i = hint
    while i + 1 < len(segments) and t >= segments[i + 1].t0:
        i += 1
    return i


def segment_state(seg: Segment, t):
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


def gesture_state(window, t, P: PlanParams):
    """Gesture hand inside its window: rises GESTURE_IN s from 15 cm below while forming the
    shape, holds, drops out of view keeping the shape."""
    t_in, t_out, shape = window
    home = np.array(
        [
            abs(P.gesture_palm_home[0]) * (1.0 if P.gesture_hand == 'right' else -1.0),
            P.gesture_palm_home[1],
            P.gesture_palm_home[2],
        ]
    )
    low = home - np.array([0.0, 0.15, 0.0])
    target_rot = R_THUMBS_UP if shape == 'thumbs_up' else np.eye(3)
    if P.gesture_hand == 'left' and shape == 'thumbs_up':
        target_rot = R_THUMBS_UP.T  # mirror: a left palm faces +x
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


class HandNoise:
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
            g = max(g, CLUTCH_GRAB + 0.03)  # a held fist never flickers below the clutch
        pinch, sph, width = SHAPE_FIELDS[shape]
        return HandSample(
            is_present=True,
            palm_center=palm + trem + rng.normal(0.0, P.position_noise, 3),
            palm_velocity=vel + trem_v + rng.normal(0.0, P.velocity_noise, 3),
            palm_normal=R @ N_DOWN,
            palm_direction=R @ D_FWD,
            grab_strength=g,
            pinch_strength=float(np.clip(pinch + rng.normal(0, 0.01), 0, 1)),
            sphere_radius=float(sph + rng.normal(0, 0.001)),
            palm_width=width,
            time_visible=float(t - visible),
            hand_id=hand_id,
            phase=phase,
        )


def sample_frames(segments, windows, withdraw_t, duration, P: PlanParams, rng) -> List[Frame]:
    """The Leap frames of a plan: arm hand from `segments` (absent from withdraw_t and in the
    drop-outs), gesture hand inside `windows`; draws from `rng` in a fixed order (reproducible)."""
    times = []
    t = 0.0
    dt0 = 1.0 / P.rate_hz
    while t < duration:
        times.append(t)
        t += float(np.clip(dt0 + rng.normal(0.0, P.rate_jitter), 1.0 / 125.0, 1.0 / 95.0))

    # drop-outs of the arm hand inside non-driving, non-fist segments long enough
    busy = [(a - 0.1, b_ + 0.1) for a, b_, _ in windows]
    eligible = [
        s
        for s in segments
        if not s.driving
        and s.t0 + s.dur < withdraw_t
        and s.dur > P.dropout_s[1] + 0.2
        and 'fist' not in (s.a.shape, s.b.shape)
        and not s.phase.startswith('gesture')
        and not any(a < s.t0 + s.dur and s.t0 < b_ for a, b_ in busy)
    ]
    drops = []
    if eligible and P.n_dropouts > 0:
        idx = rng.choice(len(eligible), size=min(P.n_dropouts, len(eligible)), replace=False)
        for i in sorted(idx):
            s = eligible[i]
            L = rng.uniform(*P.dropout_s)
            a = s.t0 + 0.1 + rng.uniform(0, s.dur - L - 0.2)
            drops.append((a, a + L))

    arm_noise = HandNoise(np.random.default_rng(rng.integers(1 << 62)), P)
    gest_noise = HandNoise(np.random.default_rng(rng.integers(1 << 62)), P)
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
        hint = segment_at(segments, t, hint)
        seg = segments[hint]
        present = t < withdraw_t and not any(a <= t < b_ for a, b_ in drops)
        if present:
            if not was_present:  # Leap gives a reacquired hand a new id
                hand_id, next_id = next_id, next_id + 1
                visible_since = t
            arm = arm_noise.sample(t, *segment_state(seg, t), hand_id, visible_since, seg.phase)
        else:
            arm = replace(ABSENT, phase=seg.phase)
        was_present = present
        gest = ABSENT
        if two_hands:
            for w in windows:
                if w[0] <= t < w[1]:
                    gid = 1000 + windows.index(w)
                    gest = gest_noise.sample(t, *gesture_state(w, t, P), gid, w[0], 'gesture')
        left, right = (arm, gest) if P.arm_hand == 'left' else (gest, arm)
        frames.append(Frame(float(t), i + 1000, float(fps), left, right))
    return frames
