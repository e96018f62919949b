"""ur_driver_node's decisions on realtime packets and /joint_speed messages, without ROS."""

import math
from types import SimpleNamespace

import pytest

from hand_teleop_kinematics.ur5_model import JOINT_NAMES
from hand_teleop_ur_driver import realtime_state as rs
from hand_teleop_ur_driver.ur_speed_command import (
    SpeedCommandError,
    SpeedLimits,
    command_from_trajectory,
    names_ignored,
)


def packet(time=1.0, q=0.0, robot_mode=7.0, safety_mode=1.0):
    return {
        'time': time,
        'q_actual': [q] * 6,
        'qd_actual': [0.0] * 6,
        'i_actual': [0.0] * 6,
        'tool_vector_actual': [0.0] * 6,
        'robot_mode': robot_mode,
        'safety_mode': safety_mode,
    }


def test_each_packet_time_passes_once():
    gate = rs.PacketGate()
    assert gate.classify(packet(1.0)) == rs.NEW
    assert gate.classify(packet(1.0)) == rs.REPEATED
    assert gate.classify(packet(1.008)) == rs.NEW


def test_reset_lets_the_same_time_pass_again():
    gate = rs.PacketGate()
    gate.classify(packet(1.0))
    gate.reset()
    assert gate.classify(packet(1.0)) == rs.NEW


@pytest.mark.parametrize(
    'pkt', [packet(q=math.nan), packet(q=math.inf), packet(robot_mode=math.nan), packet(safety_mode=-math.inf)]
)
def test_non_finite_packets_are_dropped_and_not_remembered(pkt):
    gate = rs.PacketGate()
    assert gate.classify(pkt) == rs.NOT_FINITE
    assert gate.classify(packet(pkt['time'])) == rs.NEW


def test_stamps_are_the_read_time_and_strictly_increase():
    st = rs.StrictlyIncreasingStamp()
    assert st.next(10_000_000_000, 0.002) == 9_998_000_000
    assert st.next(10_000_000_000, 0.002) == 9_998_000_000 + rs.STAMP_STEP_NS  # same read: moved on
    assert st.next(9_000_000_000, 0.0) == 9_998_000_000 + 2 * rs.STAMP_STEP_NS  # clock went back
    assert st.next(20_000_000_000, -1.0) == 20_000_000_000  # negative age: none


def test_mode_names_known_and_unknown():
    assert rs.mode_names(packet(robot_mode=7.0, safety_mode=1.0)) == ('RUNNING', 'NORMAL')
    assert rs.mode_names(packet(robot_mode=42.0, safety_mode=77.0)) == ('MODE_42', 'SAFETY_77')


def test_mode_latch_reports_changes_only():
    latch = rs.ModeLatch()
    assert latch.update('RUNNING', 'NORMAL') == ('RUNNING', 'NORMAL')
    assert latch.update('RUNNING', 'NORMAL') == (None, None)
    assert latch.update('RUNNING', 'PROTECTIVE_STOP') == (None, 'PROTECTIVE_STOP')
    assert latch.update('NO_CONNECTION', 'NO_CONNECTION') == ('NO_CONNECTION', 'NO_CONNECTION')


def point(velocities, accelerations=()):
    return SimpleNamespace(velocities=list(velocities), accelerations=list(accelerations))


def test_only_the_first_point_counts():
    cmd = command_from_trajectory([point([0.1] * 6), point([9.0] * 6)], SpeedLimits())
    assert cmd.qd == (0.1,) * 6


def test_trajectory_without_points_is_ignored():
    with pytest.raises(SpeedCommandError, match='without points'):
        command_from_trajectory([], SpeedLimits())


def test_joint_names_other_than_ours_are_reported_as_ignored():
    prefixed = ['ur5_' + n for n in JOINT_NAMES]
    assert not names_ignored([], prefixed)
    assert not names_ignored(list(JOINT_NAMES), prefixed)
    assert not names_ignored(prefixed, prefixed)
    assert names_ignored(list(reversed(JOINT_NAMES)), prefixed)
