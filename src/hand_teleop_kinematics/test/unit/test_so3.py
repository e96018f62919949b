"""so3, the one rotation helper: quaternions <-> matrices, rotation vectors near pi, quaternion angles
(the scalar hot paths are checked against numpy in hand_teleop_control's test_hot_path_equivalence)."""

import math

import numpy as np
import pytest

from hand_teleop_kinematics import so3


def test_matrix_from_quaternion_is_a_rotation():
    q = (math.sin(0.3), 0.0, 0.0, math.cos(0.3))
    R = so3.matrix_from_quaternion(q)
    assert np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R @ [0, 1, 0], [0, math.cos(0.6), math.sin(0.6)])


@pytest.mark.parametrize(
    'rv',
    [
        (0.0, 0.0, 0.0),
        (0.3, -0.2, 0.1),
        (math.pi - 1e-9, 0, 0),
        (0, 0, math.pi),
        (-2.0, 1.0, 0.5),
        (0.0, -math.pi * 0.999, 0.0),
        (1.0, 1.0, 1.0),
    ],
)
def test_quaternion_round_trip(rv):
    R = so3.exp(np.array(rv, dtype=float))
    q = so3.quaternion_from_matrix(R)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert np.allclose(so3.matrix_from_quaternion(q), R, atol=1e-12)


def test_log_near_pi_keeps_the_angle_and_a_half_turn():
    for axis in ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, -1, 1)):
        n = np.array(axis, dtype=float) / np.linalg.norm(axis)
        for th in (math.pi, math.pi - 1e-5, math.pi - 1e-3):
            assert np.linalg.norm(so3.log(so3.exp(th * n))) == pytest.approx(th, abs=1e-9)
        assert np.allclose(so3.exp(so3.log(so3.exp(math.pi * n))), so3.exp(math.pi * n), atol=1e-12)


def test_quaternion_angle():
    a = (0.0, 0.0, 0.0, 1.0)
    b = (0.0, 0.0, math.sin(0.25), math.cos(0.25))
    assert so3.quaternion_angle(a, b) == pytest.approx(0.5)
    assert so3.quaternion_angle(a, tuple(-x for x in b)) == pytest.approx(0.5)  # q and -q: same rotation
    assert so3.quaternion_angle((0, 0, 0, 2.0), (0, 0, 0, 1.0)) == 0.0  # any norm
