"""Hand mapping: Unity world frame -> base_link, the paper's H, and rejection of degenerate input."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hand_teleop_control.hand_mapping import (
    UNITY2ROS,
    UNITY_SWAP_YZ,
    HandMapping,
    HandSample,
    InvalidHand,
    check_unity_to_base,
    from_msg,
    hand_of,
    map_hand,
)

M_DEFAULT = HandMapping()


def sample(side='left', pos=(0.0, 0.2, 0.1), normal=(0.0, -1.0, 0.0), direction=(0.0, 0.0, 1.0), **kw):
    """Unity frame: palm down (normal -y), fingers forward (+z)."""
    return HandSample(
        side=side,
        is_present=kw.pop('present', True),
        grab_strength=kw.pop('grab', 0.5),
        pinch_strength=kw.pop('pinch', 0.0),
        palm_position=np.array(pos, float),
        palm_normal=np.array(normal, float),
        palm_direction=np.array(direction, float),
        **kw,
    )


def test_default_mapping_axes():
    # operator forward (Unity +z) -> base_link +x, up (Unity +y) -> +z, right (Unity +x) -> -y
    for u, b in (((0, 0, 1), (1, 0, 0)), ((0, 1, 0), (0, 0, 1)), ((1, 0, 0), (0, -1, 0))):
        h = map_hand(sample(pos=u), M_DEFAULT)
        np.testing.assert_allclose(h.position, b, atol=1e-12)


def test_scale_and_custom_matrix():
    m = HandMapping.from_params(UNITY_SWAP_YZ, 2.0)
    h = map_hand(sample(pos=(0.1, 0.2, 0.3)), m)
    np.testing.assert_allclose(h.position, [0.2, 0.6, 0.4], atol=1e-12)


@pytest.mark.parametrize(
    'bad,why',
    [
        ([1, 0, 0, 0, 1, 0, 0, 0, 1], 'det'),
        ([1, 0, 0, 0, 1, 0, 0, 0, 2], 'orthonormal'),
        ([float('nan')] * 9, 'finite'),
        ([1, 0, 0], '9 numbers'),
    ],
)
def test_matrix_validation(bad, why):
    err = check_unity_to_base(bad)
    assert err is not None and why in err
    with pytest.raises(ValueError):
        HandMapping.from_params(bad, 1.0)


def test_matrix_validation_accepts_conventions():
    assert check_unity_to_base(UNITY2ROS) is None
    assert check_unity_to_base(UNITY_SWAP_YZ) is None
    with pytest.raises(ValueError):
        HandMapping.from_params(UNITY2ROS, 0.0)


def test_left_hand_H_thumb_points_to_the_thumb():
    # Left hand, palm down, fingers forward: the thumb is on the operator's right = base_link -y.
    h = map_hand(sample('left'), M_DEFAULT)
    np.testing.assert_allclose(h.H[:, 0], [0, 0, -1], atol=1e-12)  # normal down
    np.testing.assert_allclose(h.H[:, 1], [1, 0, 0], atol=1e-12)  # direction forward
    np.testing.assert_allclose(h.thumb_direction, [0, -1, 0], atol=1e-12)
    np.testing.assert_allclose(h.H[:, 2], np.cross(h.H[:, 0], h.H[:, 1]), atol=1e-12)
    assert np.linalg.det(h.H) == pytest.approx(1.0)


def test_right_hand_is_the_mirror():
    h = map_hand(sample('right'), M_DEFAULT)
    np.testing.assert_allclose(h.thumb_direction, [0, 1, 0], atol=1e-12)  # operator's left
    assert np.linalg.det(h.H) == pytest.approx(-1.0)
    assert np.linalg.det(h.rotation) == pytest.approx(1.0)


def test_T_same_for_H_and_proper_rotation():
    a = map_hand(sample('right'), M_DEFAULT)
    c, s = math.cos(0.3), math.sin(0.3)
    b = map_hand(sample('right', normal=(s, -c, 0.0), direction=(0.0, 0.0, 1.0)), M_DEFAULT)
    T_H = b.H @ np.linalg.inv(a.H)
    T_R = b.rotation @ a.rotation.T
    np.testing.assert_allclose(T_H, T_R, atol=1e-12)
    assert np.linalg.det(T_H) == pytest.approx(1.0)


def test_reorthonormalised_keeps_direction():
    n = np.array([0.0, -1.0, 0.1])
    n = n / np.linalg.norm(n)  # ~5.7 deg off perpendicular
    h = map_hand(sample(normal=n), M_DEFAULT)
    np.testing.assert_allclose(h.H.T @ h.H, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(h.H[:, 1], [1, 0, 0], atol=1e-12)


@pytest.mark.parametrize(
    'kw,reason',
    [
        (dict(normal=(float('nan'), -1, 0)), 'not finite'),
        (dict(direction=(0, 0, float('inf'))), 'not finite'),
        (dict(pos=(0, float('nan'), 0)), 'palm position'),
        (dict(pos=(0, float('inf'), 0)), 'palm position'),
        (dict(normal=(0, 0, 0)), 'zero'),
        (dict(direction=(0, 0, 1.2)), 'not a unit'),
        (dict(normal=(0, -0.5, 0)), 'not a unit'),
        (dict(normal=(0, -0.6, 0.8)), 'perpendicular'),
        (dict(grab=float('nan')), 'grab_strength'),
        (dict(pinch=2.0), 'pinch_strength'),
        (dict(present=False), 'not present'),
        (dict(side='middle'), 'side'),
    ],
)
def test_degenerate_input_rejected_with_reason(kw, reason):
    with pytest.raises(InvalidHand) as e:
        map_hand(sample(**kw), M_DEFAULT)
    assert reason in str(e.value)


def test_strengths_clipped():
    h = map_hand(sample(grab=1.02, pinch=-0.01), M_DEFAULT)
    assert h.grab_strength == 1.0 and h.pinch_strength == 0.0


def _fake_hand(**kw):
    def v(x, y, z):
        return SimpleNamespace(x=x, y=y, z=z)

    d = dict(
        header=SimpleNamespace(stamp=SimpleNamespace(secs=3, nsecs=500000000)),
        lmc_hand_id=7,
        is_present=True,
        grab_strength=0.9,
        pinch_strength=0.1,
        palm_velocity=[0.1, 0.0, 0.0],
        palm_center=v(0.1, 0.2, 0.3),
        palm_width=0.08,
        sphere_radius=0.05,
        confidence=1.0,
        time_visible=2.0,
        palm_normal=v(0, -1, 0),
        palm_direction=v(0, 0, 1),
    )
    d.update(kw)
    return SimpleNamespace(**d)


def test_from_msg_duck_typed():
    s = from_msg(_fake_hand(), 'left')
    assert s.stamp == pytest.approx(3.5) and s.hand_id == 7 and s.grab_strength == pytest.approx(0.9)
    np.testing.assert_allclose(s.palm_position, [0.1, 0.2, 0.3])
    np.testing.assert_allclose(s.palm_velocity, [0.1, 0.0, 0.0])
    s2 = from_msg(_fake_hand(palm_velocity=[]), 'right', stamp=1.0)
    assert s2.palm_velocity is None and s2.stamp == 1.0 and s2.side == 'right'


def test_from_real_message_and_hand_of():
    from hand_teleop_msgs.msg import Human_Orion

    m = Human_Orion()
    m.left_hand.is_present = True
    m.left_hand.palm_center.z = 0.25
    m.left_hand.palm_normal.y = -1.0
    m.left_hand.palm_direction.z = 1.0
    m.right_hand.is_present = False
    h = map_hand(from_msg(hand_of(m, 'left'), 'left'), M_DEFAULT)
    np.testing.assert_allclose(h.position, [0.25, 0, 0], atol=1e-7)
    with pytest.raises(InvalidHand):
        map_hand(from_msg(hand_of(m, 'right'), 'right'), M_DEFAULT)
    with pytest.raises(ValueError):
        hand_of(m, 'up')
