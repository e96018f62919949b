"""Hand pipeline: message -> validated, filtered base_link hand; filter clock; bad frames."""

import math

import numpy as np
import pytest

from hand_teleop_control.filters import OneEuroParams
from hand_teleop_control.hand_mapping import HandMapping
from hand_teleop_control.hand_pipeline import HandPipeline, feed_frame
from hand_teleop_msgs.msg import Human_Orion

OFF = OneEuroParams(enabled=False)
ON = OneEuroParams(min_cutoff=2.0, beta=40.0)


def msg(z, side='left', stamp=0.0, normal=(0.0, -1.0, 0.0), grab=1.0):
    m = Human_Orion()
    m.header.stamp.secs = int(stamp)
    m.header.stamp.nsecs = int(round((stamp - int(stamp)) * 1e9))
    h = m.left_hand if side == 'left' else m.right_hand
    h.is_present = True
    h.grab_strength = grab
    h.palm_center.z = z
    h.palm_normal.x, h.palm_normal.y, h.palm_normal.z = normal
    h.palm_direction.z = 1.0
    return m


def test_unfiltered_maps_to_base_link_and_paper_H():
    p = HandPipeline('right', HandMapping(), OFF, OFF)
    h, why = p(msg(0.3, 'right', 1.0), 10.0)
    assert why == ''
    np.testing.assert_allclose(h.position, [0.3, 0, 0], atol=1e-12)
    np.testing.assert_allclose(h.thumb_direction, [0, 1, 0], atol=1e-12)  # right hand: mirror
    assert np.linalg.det(h.rotation) == pytest.approx(1.0)


def test_rejected_frames_give_reason_and_reset():
    p = HandPipeline('left', HandMapping(), ON, ON)
    assert p(msg(0.0, stamp=1.0), 10.0)[0] is not None
    h, why = p(msg(0.0, stamp=1.01, normal=(math.nan, -1.0, 0.0)), 10.01)
    assert h is None and 'palm_normal' in why
    h, why = p(msg(0.0, 'right', 1.02), 10.02)  # left hand absent in this message
    assert h is None and 'not present' in why
    # After the reset the filter restarts at the new sample (no drag from the old position).
    h, _ = p(msg(0.2, stamp=1.03), 10.03)
    np.testing.assert_allclose(h.position, [0.2, 0, 0], atol=1e-12)


def test_filter_clock_prefers_stamps_and_survives_bad_ones():
    p = HandPipeline('left', HandMapping(), ON, ON)
    assert p._clock(5.0, 100.0) == 100.0
    assert p._clock(5.01, 100.0001) == pytest.approx(100.01)  # burst arrival: stamp step used
    assert p._clock(5.01, 100.02) == pytest.approx(100.01 + 0.0199)  # duplicate stamp: arrival step
    t = p._clock(0.0, 100.03)  # no stamp: arrival step
    assert t > 100.02
    t2 = p._clock(3.0, 100.04)  # stamp jumped back: arrival step
    assert t2 == pytest.approx(t + 0.01)


def test_filtered_motion_lags_little():
    p = HandPipeline('left', HandMapping(), ON, ON)
    for i in range(100):
        h, _ = p(msg(0.5 * i / 100.0, stamp=1.0 + i / 100.0), 50.0 + i / 100.0)
    assert abs(h.position[0] - 0.5 * 99 / 100.0) < 0.01


def test_restart_filters_passes_the_next_frame_raw():
    p = HandPipeline('left', HandMapping(), ON, ON)
    for k in range(50):  # a moving hand: the filter lags behind it
        h, _ = p(msg(0.002 * k, stamp=1.0 + 0.01 * k), 10.0 + 0.01 * k)
    assert abs(h.position[0] - 0.098) > 1e-4
    p.restart_filters()
    h, _ = p(msg(0.1, stamp=1.5), 10.5)
    assert h.position[0] == pytest.approx(0.1, abs=1e-12)


class _Clutch:
    """The part of ArmController that feed_frame uses: hand_frame() and engaged (grab >= 0.9)."""

    def __init__(self):
        self.engaged = False
        self.frames = []

    def hand_frame(self, hand, arrival, reason=''):
        self.engaged = hand is not None and hand.grab_strength >= 0.9
        self.frames.append((hand, arrival, reason))


def test_feed_frame_restarts_the_filters_while_the_clutch_is_open():
    """As the arm nodes feed a frame: pipeline -> hand_frame; an open clutch restarts the filters,
    so the frame that engages it passes raw (the anchor is the palm, not a lagging estimate)."""
    p, ctrl = HandPipeline('left', HandMapping(), ON, ON), _Clutch()
    for k in range(50):  # the open hand moves: nothing is filtered
        feed_frame(p, ctrl, msg(0.002 * k, stamp=1.0 + 0.01 * k, grab=0.5), 10.0 + 0.01 * k)
        assert ctrl.frames[-1][0].position[0] == pytest.approx(0.002 * k, abs=1e-12)
    feed_frame(p, ctrl, msg(0.1, stamp=1.5), 10.5)  # the fist engages the clutch
    assert ctrl.engaged and ctrl.frames[-1][0].position[0] == pytest.approx(0.1, abs=1e-12)
    feed_frame(p, ctrl, msg(0.12, stamp=1.51), 10.51)  # engaged: filtered again
    assert 0.1 < ctrl.frames[-1][0].position[0] < 0.12
    feed_frame(p, ctrl, msg(0.12, 'right', 1.52), 10.52)  # left hand absent: reason passed
    assert ctrl.frames[-1][0] is None and 'not present' in ctrl.frames[-1][2]
