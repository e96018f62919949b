"""Unit tests of grasp_policy: which hand frames and console commands reach the gripper (the hand
driving rule, the open/close/activate/reset registers, the events)."""

import pytest

from hand_teleop_control.control_laws import GraspConfig, GraspController
from hand_teleop_control.grasp_policy import CommandOutcome, GraspPolicy
from hand_teleop_gripper.robotiq_registers import COMMAND_FIELDS

MANIP = 'manipulating/grasping'
HAND_TIMEOUT = 0.5
COMMAND_SPEED = 128
CFG = GraspConfig()


@pytest.fixture
def policy():
    return GraspPolicy(GraspController(CFG), HAND_TIMEOUT, COMMAND_SPEED)


def frame(p, t, grab=0.5, present=True, mode=MANIP, stopped=False):
    return p.on_hand(present, grab, t, t, mode, stopped)


def test_hand_drives_only_in_manipulating_mode_without_the_stop(policy):
    assert frame(policy, 0.0, mode='reaching') is None
    assert frame(policy, 0.01, stopped=True) is None
    assert frame(policy, 0.02, present=False) is None
    assert frame(policy, 0.03, grab=float('nan')) is None
    regs = frame(policy, 0.04, grab=1.0)
    assert (regs['rACT'], regs['rGTO'], regs['rPRA'], regs['rFRA']) == (1, 1, CFG.position_max, CFG.force)
    assert policy.last_command == {k: regs[k] for k in ('rPRA', 'rSPA', 'rFRA')}
    assert policy.take_events() == {'software_stop': 1, 'hand_lost': 1, 'invalid_hand': 1, 'commands': 1}
    assert policy.events == {}
    frame(policy, 0.05, present=False)
    assert policy.last_command is None


def test_console_commands_when_the_hand_does_not_drive(policy):
    regs = policy.on_command('activate', 'idle', False, 0.0)
    assert (regs['rACT'], regs['rGTO'], regs['rPRA'], regs['rSPA']) == (1, 1, 0, COMMAND_SPEED)
    regs = policy.on_command('close', 'idle', False, 0.1)
    assert (regs['rPRA'], regs['rPRB'], regs['rPRC']) == (CFG.position_max,) * 3
    assert (regs['rSPA'], regs['rSPB'], regs['rSPC']) == (COMMAND_SPEED,) * 3
    assert (regs['rFRA'], regs['rFRB'], regs['rFRC']) == (CFG.force,) * 3
    regs = policy.on_command('activate', 'idle', False, 0.2)  # keeps the position request
    assert (regs['rACT'], regs['rGTO'], regs['rPRA']) == (1, 1, CFG.position_max)
    assert policy.on_command('open', 'idle', False, 0.3)['rPRA'] == 0
    assert policy.on_command('reset', 'idle', False, 0.4) == {k: 0 for k in COMMAND_FIELDS}
    assert policy.last_gripper_command == CommandOutcome('reset', True)
    assert policy.on_command('explode', 'idle', False, 0.5) is None
    assert policy.last_gripper_command == CommandOutcome('explode', False, 'unknown')
    assert policy.take_events() == {
        'gripper_command_activate': 2,
        'gripper_command_close': 1,
        'gripper_command_open': 1,
        'gripper_command_reset': 1,
        'gripper_command_unknown': 1,
    }


def test_open_close_refused_while_the_hand_drives(policy):
    frame(policy, 1.0)
    assert policy.hand_driving(MANIP, False, 1.2)
    for c in ('close', 'open'):
        assert policy.on_command(c, MANIP, False, 1.2) is None
        assert policy.last_gripper_command == CommandOutcome(c, False, 'hand_driving')
    assert policy.on_command('activate', MANIP, False, 1.2) is not None
    assert policy.on_command('reset', MANIP, False, 1.2) is not None
    assert policy.take_events()['gripper_command_ignored'] == 2


def test_the_hand_does_not_drive_when_stopped_stale_absent_or_in_another_mode(policy):
    frame(policy, 1.0)
    assert not policy.hand_driving(MANIP, True, 1.1)
    assert policy.on_command('close', MANIP, True, 1.1)['rPRA'] == CFG.position_max
    assert not policy.hand_driving('reaching', False, 1.1)
    assert policy.hand_driving(MANIP, False, 1.0 + HAND_TIMEOUT)
    assert not policy.hand_driving(MANIP, False, 1.0 + HAND_TIMEOUT + 0.01)
    assert policy.on_command('open', MANIP, False, 1.0 + HAND_TIMEOUT + 0.01)['rPRA'] == 0
    frame(policy, 2.0, present=False)
    assert not policy.hand_driving(MANIP, False, 2.0)


def test_a_gap_or_a_console_command_restarts_the_grab_speed_estimate(policy):
    frame(policy, 0.0, grab=0.2)
    fast = frame(policy, 0.05, grab=0.8)
    assert fast['rSPA'] > CFG.speed_floor
    assert frame(policy, 0.05 + CFG.max_frame_interval + 0.01, grab=0.2)['rSPA'] == CFG.speed_floor
    policy.on_command('activate', MANIP, False, 0.2)
    assert frame(policy, 0.21, grab=0.8)['rSPA'] == CFG.speed_floor
