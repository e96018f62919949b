"""Unit tests of gesture_mode: the selector maps one hand of each Human_Orion frame, classifies it,
and keeps why a frame gave no gesture."""

import math

from hand_teleop_control.control_laws import MANIPULATING, REACHING
from hand_teleop_control.gesture_mode import GestureModeSelector
from hand_teleop_control.gestures import THUMBS_UP, GestureConfig
from hand_teleop_control.hand_mapping import HandMapping
from hand_teleop_msgs.msg import Human_Orion

CFG = GestureConfig()


def frame(grab, roll_deg=90.0, present=True):
    """Right hand, fingers forward; roll 90: palm facing left (thumb up)."""
    m = Human_Orion()
    h = m.right_hand
    h.is_present, h.grab_strength = present, grab
    h.palm_center.x, h.palm_center.y = 0.2, 0.2
    r = math.radians(roll_deg)
    h.palm_normal.x, h.palm_normal.y = -math.sin(r), -math.cos(r)
    h.palm_direction.z = 1.0
    return m


def feed(sel, msg, t0, duration, rate=100.0):
    modes = [sel.update(msg, t0 + i / rate) for i in range(int(round(duration * rate)))]
    return [m for m in modes if m is not None]


def test_thumbs_up_then_open_hand_select_the_modes():
    sel = GestureModeSelector(CFG, HandMapping(), 'right')
    assert feed(sel, frame(0.95), 0.0, CFG.hold_time + 0.1) == [REACHING]
    assert sel.mode == REACHING and sel.gesture == THUMBS_UP and sel.last_reject == ''
    assert feed(sel, frame(0.0, 0.0), 1.0, CFG.hold_time + 0.1) == [MANIPULATING]


def test_absent_or_degenerate_hand_is_no_gesture_with_the_reason():
    sel = GestureModeSelector(CFG, HandMapping(), 'right')
    feed(sel, frame(0.95), 0.0, CFG.hold_time / 2)
    assert sel.update(frame(0.95, present=False), 1.0) is None
    assert sel.gesture is None and 'not present' in sel.last_reject
    bad = frame(0.95)
    bad.right_hand.palm_direction.z = 0.0
    assert sel.update(bad, 1.01) is None and sel.last_reject
    assert sel.update(None, 1.02) is None and sel.last_reject  # a malformed message
    assert sel.mode is None
