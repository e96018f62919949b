"""gripper_driver_node's write decisions and parameter checks, without ROS."""

import subprocess
import sys
from types import SimpleNamespace

from hand_teleop_common.params import validate
from hand_teleop_gripper import robotiq_registers as rq
from hand_teleop_gripper.command_writes import CommandWrites, command_from_msg
from hand_teleop_gripper.gripper_params import PARAMS, start_problems

CMD = {name: 0 for name in rq.COMMAND_FIELDS}


def test_declaration_module_imports_no_rospy():
    code = 'import sys, hand_teleop_gripper.gripper_params; sys.exit("rospy" in sys.modules)'
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0


def test_reconnect_min_above_max_refuses_to_start():
    assert start_problems(validate(PARAMS, {})) == []
    assert start_problems(validate(PARAMS, {'reconnect_min': 3.0, 'reconnect_max': 2.0}))


def test_command_from_msg_reads_every_command_field_as_int():
    msg = SimpleNamespace(**{name: True if name == 'rACT' else 0 for name in rq.COMMAND_FIELDS})
    cmd = command_from_msg(msg)
    assert list(cmd) == list(rq.COMMAND_FIELDS) and cmd['rACT'] == 1 and type(cmd['rACT']) is int


def test_nothing_to_write_before_the_first_command():
    assert CommandWrites(0.01, 0.02).choose(None) == (None, {})


def test_out_of_range_fields_are_clamped_and_reported():
    cmd, clamped = CommandWrites(0.01, 0.02).choose(dict(CMD, rPRA=300))
    assert cmd == rq.clamp_command(dict(CMD, rPRA=300)) and clamped == {'rPRA': 300}


def test_writes_are_spaced_by_the_minimum_interval():
    w = CommandWrites(0.01, 0.02)
    assert w.wait_time(5.0, next_read=5.02, pending=True) == 0.0  # first command: at once
    w.written(CMD, 5.0)
    assert w.write_at() == 5.01
    assert abs(w.wait_time(5.002, next_read=5.02, pending=True) - 0.008) < 1e-9
    assert abs(w.wait_time(5.002, next_read=5.02, pending=False) - 0.018) < 1e-9  # only the status read


def test_a_failed_write_waits_for_the_next_status_tick():
    w = CommandWrites(0.0, 0.02)
    w.write_failed(5.0)
    assert w.write_at() == 5.02


def test_after_a_reconnect_the_last_command_is_written_again():
    w = CommandWrites(0.01, 0.02)
    assert w.connection_seen(1) == 'connected'
    assert not w.resend  # nothing written yet: nothing to repeat
    w.written(CMD, 1.0)
    assert w.connection_seen(1) is None
    assert w.connection_seen(2) == 'reconnected'
    assert w.choose(None) == (CMD, {})
    w.written(CMD, 2.0)
    assert w.choose(None) == (None, {})
