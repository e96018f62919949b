"""Byte-exact tests of the Modbus TCP codec (MBAP + FC04/FC16 + exceptions), with frames typed in
by hand from the Modbus Application Protocol layout and reference/leap_and_robotiq.md §4.3."""

import pytest

from hand_teleop_gripper import modbus_tcp as mb


def test_fc04_request_bytes():
    # Read 8 input registers from 0x0000, unit 2, transaction 0x0001 (the gripper status read).
    frame = mb.build_read_input_registers_request(1, 2, 0x0000, 8)
    assert frame == bytes.fromhex('000100000006020400000008')
    f, rest = mb.parse_frame(frame)
    assert rest == b'' and f.transaction_id == 1 and f.unit_id == 2 and f.function == 4
    assert mb.parse_read_input_registers_request(f.pdu) == (0, 8)


def test_fc04_response_bytes():
    regs = [0x3100, 0x0000, 0x0000, 0x0000, 0x0000, 0x0000, 0x0000, 0x0000]
    frame = mb.build_read_input_registers_response(0x1234, 2, regs)
    assert frame == bytes.fromhex('1234000000130204103100' + '0000' * 7)
    f, _ = mb.parse_frame(frame)
    assert mb.parse_read_input_registers_response(f.pdu, expected_count=8) == regs
    with pytest.raises(mb.ModbusError, match='expected 4'):
        mb.parse_read_input_registers_response(f.pdu, expected_count=4)


def test_fc16_request_and_response_bytes():
    # Activation write (b0 = 0x01): 8 registers from 0x0000.
    regs = [0x0100] + [0] * 7
    frame = mb.build_write_multiple_registers_request(7, 2, 0x0000, regs)
    assert frame == bytes.fromhex('000700000017021000000008100100' + '0000' * 7)
    f, _ = mb.parse_frame(frame)
    assert mb.parse_write_multiple_registers_request(f.pdu) == (0, regs)
    resp = mb.build_write_multiple_registers_response(7, 2, 0, 8)
    assert resp == bytes.fromhex('000700000006021000000008')
    f, _ = mb.parse_frame(resp)
    assert mb.parse_write_multiple_registers_response(f.pdu) == (0, 8)


def test_exception_response():
    frame = mb.build_exception_response(9, 2, 0x03, mb.ILLEGAL_FUNCTION)
    assert frame == bytes.fromhex('000900000003028301')
    f, _ = mb.parse_frame(mb.build_exception_response(9, 2, 0x04, mb.ILLEGAL_DATA_ADDRESS))
    with pytest.raises(mb.ModbusExceptionResponse) as ei:
        mb.parse_read_input_registers_response(f.pdu)
    assert ei.value.code == 2 and ei.value.function == 4 and 'illegal data address' in str(ei.value)
    f, _ = mb.parse_frame(mb.build_exception_response(9, 2, 0x10, mb.SERVER_DEVICE_FAILURE))
    with pytest.raises(mb.ModbusExceptionResponse):
        mb.parse_write_multiple_registers_response(f.pdu)


def test_parse_frame_reassembly():
    a = mb.build_read_input_registers_request(1, 2, 0, 8)
    b = mb.build_write_multiple_registers_request(2, 2, 0, [1, 2])
    stream = a + b
    f, rest = mb.parse_frame(stream[:5])
    assert f is None and rest == stream[:5]
    f, rest = mb.parse_frame(stream[: len(a) + 3])
    assert f.transaction_id == 1 and rest == b[:3]
    f2, rest2 = mb.parse_frame(rest)
    assert f2 is None
    f2, rest2 = mb.parse_frame(rest + b[3:])
    assert f2.transaction_id == 2 and rest2 == b''


@pytest.mark.parametrize(
    'garbage,match',
    [
        (bytes.fromhex('0001000100060204000008'), 'protocol id'),
        (bytes.fromhex('00010000000102'), 'length field 1'),
        (bytes.fromhex('00010000ffff02'), 'length field 65535'),
        (b'GET / HTTP/1.1\r\n', 'protocol id'),
    ],
)
def test_parse_frame_rejects_garbage(garbage, match):
    with pytest.raises(mb.ModbusError, match=match):
        mb.parse_frame(garbage)


def test_bad_requests_carry_exception_code():
    with pytest.raises(mb.ModbusError) as ei:
        mb.parse_read_input_registers_request(bytes.fromhex('0400000000'))  # count 0
    assert ei.value.code == mb.ILLEGAL_DATA_VALUE
    with pytest.raises(mb.ModbusError) as ei:
        mb.parse_read_input_registers_request(bytes.fromhex('040000007e'))  # 126 > 125
    assert ei.value.code == mb.ILLEGAL_DATA_VALUE
    with pytest.raises(mb.ModbusError) as ei:  # byte count 3 for 2 registers
        mb.parse_write_multiple_registers_request(bytes.fromhex('100000000203000100'))
    assert ei.value.code == mb.ILLEGAL_DATA_VALUE
    with pytest.raises(mb.ModbusError):  # truncated data
        mb.parse_write_multiple_registers_request(bytes.fromhex('1000000002040001'))


def test_builders_validate():
    with pytest.raises(mb.ModbusError):
        mb.build_read_input_registers_request(1, 2, 0, 0)
    with pytest.raises(mb.ModbusError):
        mb.build_read_input_registers_request(70000, 2, 0, 1)
    with pytest.raises(mb.ModbusError):
        mb.build_write_multiple_registers_request(1, 2, 0, [0x10000])
    with pytest.raises(mb.ModbusError):
        mb.build_write_multiple_registers_request(1, 2, 0, [0] * 124)


def test_malformed_responses():
    with pytest.raises(mb.ModbusError, match='byte count'):
        mb.parse_read_input_registers_response(bytes.fromhex('04100000'))
    with pytest.raises(mb.ModbusError, match='not an FC04'):
        mb.parse_read_input_registers_response(bytes.fromhex('1000000008'))
    with pytest.raises(mb.ModbusError, match='not an FC16'):
        mb.parse_write_multiple_registers_response(bytes.fromhex('100000'))
