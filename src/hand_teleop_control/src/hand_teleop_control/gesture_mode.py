"""gesture_mode_node's per-frame rule (no ROS import): one hand of each Human_Orion frame ->
GestureClassifier -> the newly selected mode. A hand that cannot be mapped (absent, invalid or a
malformed message) is no gesture, and why is kept in `last_reject`."""

from typing import Optional

from hand_teleop_control.gestures import GestureClassifier, GestureConfig
from hand_teleop_control.hand_mapping import HandMapping, from_msg, hand_of, map_hand


class GestureModeSelector:
    def __init__(self, cfg: GestureConfig, mapping: HandMapping, side: str):
        self.clf = GestureClassifier(cfg)
        self.mapping = mapping
        self.side = side
        self.last_reject = ''

    def update(self, human, t: float) -> Optional[str]:
        """One Human_Orion (duck-typed) arriving at t (s). Returns the mode when it changes, else None."""
        try:
            mh = map_hand(from_msg(hand_of(human, self.side), self.side), self.mapping)
            self.last_reject = ''
        except Exception as e:  # InvalidHand or a malformed message: no gesture
            mh, self.last_reject = None, str(e) or type(e).__name__
        return self.clf.update(mh, t)

    @property
    def mode(self) -> Optional[str]:
        return self.clf.mode

    @property
    def gesture(self) -> Optional[str]:
        return self.clf.gesture


__all__ = ['GestureModeSelector']
