"""ROS-side mode classifier from the hand shape in Human_Orion (no ROS import).

The paper selects modes in Unity with Leap's Detection Example on the right hand: thumbs-up ->
"reaching", all fingers stretched out -> "manipulating/grasping". Those detectors use the
per-finger `is_extended` flags and the thumb's distal bone direction, which Human_Orion does not
carry (no finger list). This classifier uses what Human_Orion has:

* grab_strength (Leap: 0 open .. 1 when the four fingers, thumb excluded, curl into the palm),
* pinch_strength (0 .. 1, thumb tip close to another finger tip),
* the hand axes in base_link (palm normal, palm direction and the thumb-side axis of H).

thumbs-up := four fingers curled (grab >= thumbs_grab_on) AND the thumb-side axis of the hand
    points up within thumb_up_on_angle (off at thumb_up_off_angle; Leap uses 25/35 deg for the
    thumb bone) AND the thumb is not pinching (pinch <= thumbs_pinch_max).
open hand := grab <= open_grab_on (off above open_grab_off) AND pinch <= open_pinch_max.

A fist held palm-down or palm-up fails the axis test; a half-open hand (grab ~0.3-0.7) fails
both grab tests; a candidate must persist for hold_time (and the hand must stay present and
valid) before the mode changes, and the mode only changes on a new, different candidate.

Limits (documented, not fixable without finger data): a fist turned thumb-side-up with the
thumb lying on top of the index finger is indistinguishable from a thumbs-up unless Leap's
pinch_strength sees the thumb touching (it usually does, hence the pinch test); an open hand
with the fingers pressed together is still an "open hand". Use the gesture hand that does not
drive the arm (default right; the arm follows the left hand), otherwise opening the fist to
release the reaching clutch would also select manipulating mode after hold_time.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from hand_teleop_common.vocabulary import MANIPULATING, REACHING
from hand_teleop_control.hand_mapping import MappedHand

THUMBS_UP = 'thumbs_up'
OPEN_HAND = 'open_hand'
MODE_OF = {THUMBS_UP: REACHING, OPEN_HAND: MANIPULATING}


@dataclass(frozen=True)
class GestureConfig:
    hold_time: float = 0.3  # s, a gesture must persist this long to switch modes
    thumbs_grab_on: float = 0.8  # grab strength at/above which the fingers count as curled
    thumbs_grab_off: float = 0.6  # ... and below which they no longer do
    thumbs_pinch_max: float = 0.5  # pinch strength above which the thumb is not "up"
    thumb_up_on_angle: float = 25.0  # deg, thumb axis to world up, turns on
    thumb_up_off_angle: float = 35.0  # deg, turns off
    open_grab_on: float = 0.1  # grab strength at/below which the hand counts as open
    open_grab_off: float = 0.25  # ... and above which it no longer does
    open_pinch_max: float = 0.3  # pinch strength above which the hand is not open
    up: tuple = (0.0, 0.0, 1.0)  # world up in base_link (REP 103: +z)

    def __post_init__(self):
        if not (0 < self.thumbs_grab_off <= self.thumbs_grab_on <= 1):
            raise ValueError('need 0 < thumbs_grab_off <= thumbs_grab_on <= 1')
        if not (0 <= self.open_grab_on <= self.open_grab_off < self.thumbs_grab_off):
            raise ValueError('need 0 <= open_grab_on <= open_grab_off < thumbs_grab_off')
        if not (0 < self.thumb_up_on_angle <= self.thumb_up_off_angle < 90):
            raise ValueError('need 0 < thumb_up_on_angle <= thumb_up_off_angle < 90 deg')
        if self.hold_time < 0:
            raise ValueError('hold_time must be >= 0 s')


def thumb_up_angle(hand: MappedHand, up=(0.0, 0.0, 1.0)) -> float:
    """Angle (deg) between the hand's thumb-side axis (base_link) and world up."""
    t = hand.thumb_direction
    c = float(np.dot(t, np.asarray(up, dtype=float)) / (np.linalg.norm(t) * np.linalg.norm(up)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


class GestureClassifier:
    """Per-frame hysteresis detectors + hold time -> newly selected mode."""

    def __init__(self, cfg: GestureConfig = GestureConfig()):
        self.cfg = cfg
        self.mode: Optional[str] = None
        self.reset()

    def reset(self):
        """Forget the detector states (hand lost / invalid); the selected mode is kept."""
        self._curled = False
        self._thumb_up = False
        self._open = False
        self._candidate: Optional[str] = None
        self._since = 0.0

    @property
    def gesture(self) -> Optional[str]:
        """The gesture seen in the last frame (before the hold time), or None."""
        return self._candidate

    def update(self, hand: Optional[MappedHand], t: float) -> Optional[str]:
        """Feed one frame (None = hand absent/invalid) at time t (s). Returns the mode string when
        the selected mode changes, else None."""
        c = self.cfg
        if hand is None or not math.isfinite(t):
            self.reset()
            return None
        g, p = hand.grab_strength, hand.pinch_strength
        self._curled = g >= (c.thumbs_grab_off if self._curled else c.thumbs_grab_on)
        ang = thumb_up_angle(hand, c.up)
        self._thumb_up = ang < (c.thumb_up_off_angle if self._thumb_up else c.thumb_up_on_angle)
        self._open = g <= (c.open_grab_off if self._open else c.open_grab_on)
        gesture = None
        if self._curled and self._thumb_up and p <= c.thumbs_pinch_max:
            gesture = THUMBS_UP
        elif self._open and p <= c.open_pinch_max:
            gesture = OPEN_HAND
        if gesture != self._candidate:
            self._candidate, self._since = gesture, t
        if gesture is None or t - self._since < c.hold_time:
            return None
        mode = MODE_OF[gesture]
        if mode == self.mode:
            return None
        self.mode = mode
        return mode


__all__ = ['GestureConfig', 'GestureClassifier', 'thumb_up_angle', 'THUMBS_UP', 'OPEN_HAND', 'MODE_OF']
