"""Robotiq 3F register packing against reference/leap_and_robotiq.md §4.3, including the manual's
worked examples (activation, close on an object, open) as byte vectors."""

import pytest

from hand_teleop_gripper import robotiq_registers as rq


def test_activation_command_bytes():
    data = rq.pack_command({'rACT': 1})
    assert data == bytes.fromhex('01' + '00' * 15)
    assert rq.command_to_registers({'rACT': 1}) == [0x0100] + [0] * 7


def test_close_full_speed_force_command_bytes():
    cmd = {'rACT': 1, 'rMOD': 0, 'rGTO': 1, 'rPRA': 0xFF, 'rSPA': 0xFF, 'rFRA': 0xFF}
    data = rq.pack_command(cmd)
    assert data == bytes.fromhex('090000ffffff' + '00' * 10)
    assert rq.bytes_to_registers(data) == [0x0900, 0x00FF, 0xFFFF, 0, 0, 0, 0, 0]


def test_every_command_bit_and_byte_position():
    cmd = {
        'rACT': 1,
        'rMOD': 3,
        'rGTO': 1,
        'rATR': 1,
        'rGLV': 1,
        'rICF': 1,
        'rICS': 1,
        'rPRA': 3,
        'rSPA': 4,
        'rFRA': 5,
        'rPRB': 6,
        'rSPB': 7,
        'rFRB': 8,
        'rPRC': 9,
        'rSPC': 10,
        'rFRC': 11,
        'rPRS': 12,
        'rSPS': 13,
        'rFRS': 14,
    }
    # b0 = 1 | 3<<1 | 1<<3 | 1<<4 = 0x1F; b1 = 1 | 1<<2 | 1<<3 = 0x0D; b2 reserved; b15 pad.
    assert rq.pack_command(cmd) == bytes([0x1F, 0x0D, 0x00] + list(range(3, 15)) + [0x00])
    assert rq.unpack_command(rq.pack_command(cmd)) == cmd
    assert rq.pack_command({'rMOD': 2}) == bytes([0x04]) + bytes(15)


def test_status_activation_in_progress_and_done():
    s = rq.unpack_status(bytes([0x11]) + bytes(15))
    assert (s['gACT'], s['gIMC'], s['gGTO'], s['gSTA']) == (1, 1, 0, 0)
    s = rq.unpack_status(bytes([0x31]) + bytes(15))
    assert (s['gACT'], s['gIMC']) == (1, 3)


def test_status_closed_on_object_worked_example():
    # Status 0xB9, object byte 0xEA, positions A/B/C = 188/193/189 for a request of 255.
    data = bytes([0xB9, 0xEA, 0x00, 0xFF, 188, 0, 0, 193, 0, 0, 189, 0, 0, 0, 0, 0])
    s = rq.unpack_status(data)
    assert (s['gACT'], s['gMOD'], s['gGTO'], s['gIMC'], s['gSTA']) == (1, 0, 1, 3, 2)
    assert (s['gDTA'], s['gDTB'], s['gDTC'], s['gDTS']) == (2, 2, 2, 3)
    assert (s['gPRA'], s['gPOA'], s['gPOB'], s['gPOC']) == (255, 188, 193, 189)
    assert rq.pack_status(s) == data


def test_status_moving_and_open_worked_examples():
    assert rq.unpack_status(bytes([0x39]) + bytes(15))['gSTA'] == 0
    # Open: status 0xF9 (gSTA 3), object byte 0xFF, positions 7/6/6, scissor 137.
    data = bytes([0xF9, 0xFF, 0x00, 0x00, 7, 0, 0, 6, 0, 0, 6, 0, 0, 137, 0, 0])
    s = rq.unpack_status(data)
    assert s['gSTA'] == 3 and (s['gDTA'], s['gDTB'], s['gDTC'], s['gDTS']) == (3, 3, 3, 3)
    assert (s['gPOA'], s['gPOB'], s['gPOC'], s['gPOS']) == (7, 6, 6, 137)
    assert rq.status_to_registers(s) == [0xF9FF, 0x0000, 0x0700, 0x0006, 0x0000, 0x0600, 0x0089, 0x0000]


def test_status_fault_and_currents():
    data = bytes([0x00, 0x00, 0x07] + list(range(100, 112)) + [0])
    s = rq.unpack_status(data)
    assert s['gFLT'] == rq.FAULT_NOT_ACTIVATED
    assert [
        s[k] for k in ('gPRA', 'gPOA', 'gCUA', 'gPRB', 'gPOB', 'gCUB', 'gPRC', 'gPOC', 'gCUC', 'gPRS', 'gPOS', 'gCUS')
    ] == list(range(100, 112))
    assert rq.registers_to_status(rq.bytes_to_registers(data)) == s


def test_validation():
    with pytest.raises(ValueError, match='rMOD must be 0..3'):
        rq.pack_command({'rMOD': 4})
    with pytest.raises(ValueError, match='rPRA must be 0..255'):
        rq.pack_command({'rPRA': 256})
    with pytest.raises(ValueError, match='unknown'):
        rq.pack_command({'rFOO': 1})
    with pytest.raises(ValueError, match='16 bytes'):
        rq.unpack_status(bytes(14))
    with pytest.raises(ValueError):
        rq.registers_to_bytes([0x10000])
    assert rq.clamp_command({'rACT': 5, 'rMOD': -1, 'rPRA': 300})['rACT'] == 1
    assert rq.clamp_command({'rMOD': -1})['rMOD'] == 0
    assert rq.clamp_command({'rPRA': 300})['rPRA'] == 255


def test_register_constants():
    assert (rq.DEFAULT_PORT, rq.DEFAULT_UNIT_ID, rq.REGISTER_COUNT) == (502, 2, 8)
    assert rq.COMMAND_REGISTER_ADDRESS == 0 and rq.STATUS_REGISTER_ADDRESS == 0
