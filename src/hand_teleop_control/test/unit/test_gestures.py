"""Gesture mode classifier: thumbs-up -> reaching, open hand -> manipulating/grasping, with
hysteresis and hold time; never on a fist or a half-open hand."""

import math

import numpy as np
import pytest

from hand_teleop_control.control_laws import MANIPULATING, REACHING
from hand_teleop_control.gestures import OPEN_HAND, THUMBS_UP, GestureClassifier, GestureConfig, thumb_up_angle
from hand_teleop_control.hand_mapping import HandMapping, HandSample, InvalidHand, map_hand

M = HandMapping()
CFG = GestureConfig()


def right_hand(grab, pinch=0.0, roll_deg=90.0):
    """Right hand, fingers forward (Unity +z). roll 0: palm down; 90: palm facing left (thumb up,
    the thumbs-up pose); 180: palm up."""
    r = math.radians(roll_deg)
    # Palm normal rotates about the forward axis from down (-y) towards the operator's left (-x).
    normal = np.array([-math.sin(r), -math.cos(r), 0.0])
    s = HandSample('right', True, grab, pinch, np.array([0.1, 0.2, 0.3]), normal, np.array([0.0, 0.0, 1.0]))
    return map_hand(s, M)


def feed(clf, hand_fn, t0, duration, rate=100.0):
    modes = []
    n = int(round(duration * rate))
    for i in range(n):
        t = t0 + i / rate
        m = clf.update(hand_fn(t), t)
        if m is not None:
            modes.append((t, m))
    return modes, t0 + n / rate


def test_thumb_axis_geometry():
    assert thumb_up_angle(right_hand(1.0, roll_deg=90.0)) == pytest.approx(0.0, abs=1e-9)
    assert thumb_up_angle(right_hand(1.0, roll_deg=0.0)) == pytest.approx(90.0, abs=1e-9)
    assert thumb_up_angle(right_hand(1.0, roll_deg=180.0)) == pytest.approx(90.0, abs=1e-9)


def test_thumbs_up_selects_reaching_after_hold_time():
    clf = GestureClassifier(CFG)
    modes, _ = feed(clf, lambda t: right_hand(0.95, 0.1, 90.0), 0.0, 1.0)
    assert [m for _, m in modes] == [REACHING]
    assert modes[0][0] == pytest.approx(CFG.hold_time, abs=0.011)
    assert clf.mode == REACHING


def test_open_hand_selects_manipulating():
    clf = GestureClassifier(CFG)
    modes, _ = feed(clf, lambda t: right_hand(0.0, 0.05, 0.0), 0.0, 1.0)
    assert [m for _, m in modes] == [MANIPULATING]


def test_short_gesture_does_not_fire():
    clf = GestureClassifier(CFG)
    modes, t = feed(clf, lambda t: right_hand(0.95, 0.1, 90.0), 0.0, 0.2)
    modes2, _ = feed(clf, lambda t: right_hand(0.5, 0.1, 90.0), t, 0.5)
    assert modes == [] and modes2 == []


@pytest.mark.parametrize(
    'grab,pinch,roll',
    [
        (1.0, 0.0, 0.0),  # fist, palm down
        (1.0, 0.0, 180.0),  # fist, palm up
        (1.0, 0.9, 90.0),  # fist turned thumb-side up, thumb on the index (pinching)
        (0.5, 0.0, 90.0),  # half-open hand, thumb side up
        (0.5, 0.0, 0.0),  # half-open hand, palm down
        (0.3, 0.0, 0.0),  # slightly curled
        (0.05, 0.8, 0.0),  # open but pinching
        (0.95, 0.1, 50.0),  # thumbs-up pose tilted 40 deg away from up
    ],
)
def test_no_mode_from_fist_or_half_open(grab, pinch, roll):
    clf = GestureClassifier(CFG)
    modes, _ = feed(clf, lambda t: right_hand(grab, pinch, roll), 0.0, 2.0)
    assert modes == [] and clf.mode is None


def test_angle_hysteresis():
    clf = GestureClassifier(CFG)
    feed(clf, lambda t: right_hand(0.95, 0.1, 90.0), 0.0, 0.1)
    assert clf.gesture == THUMBS_UP
    feed(clf, lambda t: right_hand(0.95, 0.1, 90.0 - 30.0), 0.1, 0.1)  # 30 deg: between 25 and 35
    assert clf.gesture == THUMBS_UP
    feed(clf, lambda t: right_hand(0.95, 0.1, 90.0 - 40.0), 0.2, 0.1)  # 40 deg: off
    assert clf.gesture is None
    feed(clf, lambda t: right_hand(0.95, 0.1, 90.0 - 30.0), 0.3, 0.1)  # 30 deg again: stays off
    assert clf.gesture is None


def test_grab_hysteresis_open_hand():
    clf = GestureClassifier(CFG)
    feed(clf, lambda t: right_hand(0.05, 0.0, 0.0), 0.0, 0.05)
    assert clf.gesture == OPEN_HAND
    feed(clf, lambda t: right_hand(0.2, 0.0, 0.0), 0.05, 0.05)  # <= open_grab_off: still open
    assert clf.gesture == OPEN_HAND
    feed(clf, lambda t: right_hand(0.3, 0.0, 0.0), 0.1, 0.05)
    assert clf.gesture is None


def test_lost_hand_resets_hold_but_keeps_mode():
    clf = GestureClassifier(CFG)
    feed(clf, lambda t: right_hand(0.95, 0.1, 90.0), 0.0, 0.5)
    assert clf.mode == REACHING
    # open hand, interrupted by a dropout just before the hold time: no switch yet.
    feed(clf, lambda t: right_hand(0.0, 0.0, 0.0), 1.0, 0.25)
    feed(clf, lambda t: None, 1.25, 0.05)
    modes, _ = feed(clf, lambda t: right_hand(0.0, 0.0, 0.0), 1.3, 0.25)
    assert modes == [] and clf.mode == REACHING
    modes, _ = feed(clf, lambda t: right_hand(0.0, 0.0, 0.0), 1.55, 0.2)
    assert [m for _, m in modes] == [MANIPULATING]
    # the same gesture again does not re-emit
    modes, _ = feed(clf, lambda t: right_hand(0.0, 0.0, 0.0), 2.0, 1.0)
    assert modes == []


def test_nan_time_and_degenerate_hand():
    clf = GestureClassifier(CFG)
    assert clf.update(right_hand(0.95), math.nan) is None
    bad = HandSample('right', True, 0.95, 0.0, np.zeros(3), np.array([math.nan, 0, 0]), np.array([0, 0, 1.0]))
    with pytest.raises(InvalidHand):
        map_hand(bad, M)
    assert clf.update(None, 0.0) is None and clf.mode is None


@pytest.mark.parametrize(
    'kw',
    [
        dict(thumbs_grab_on=0.5, thumbs_grab_off=0.6),
        dict(open_grab_on=0.3, open_grab_off=0.2),
        dict(thumb_up_on_angle=40.0, thumb_up_off_angle=30.0),
        dict(hold_time=-1.0),
        dict(open_grab_off=0.7),
    ],
)
def test_config_validation(kw):
    with pytest.raises(ValueError):
        GestureConfig(**kw)
