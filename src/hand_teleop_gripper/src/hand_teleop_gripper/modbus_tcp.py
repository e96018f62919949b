"""Modbus TCP codec (no sockets, no ROS): MBAP header + PDU for the two functions the Robotiq 3F
gripper speaks, FC04 Read Input Registers and FC16 Write Multiple Registers, plus exception
responses and stream reassembly.

Frame (ADU): transaction id u16, protocol id u16 (= 0), length u16 (= bytes after it: unit id +
PDU), unit id u8, PDU (function code u8 + data). All big-endian. Limits from the Modbus
Application Protocol spec v1.1b3: FC04 reads 1..125 registers, FC16 writes 1..123 registers, a
PDU is at most 253 bytes (so the MBAP length field is 2..254).
"""

import struct
from dataclasses import dataclass

FC_READ_INPUT_REGISTERS = 0x04
FC_WRITE_MULTIPLE_REGISTERS = 0x10
EXCEPTION_FLAG = 0x80

# Exception codes.
ILLEGAL_FUNCTION = 0x01
ILLEGAL_DATA_ADDRESS = 0x02
ILLEGAL_DATA_VALUE = 0x03
SERVER_DEVICE_FAILURE = 0x04
EXCEPTION_NAMES = {
    ILLEGAL_FUNCTION: 'illegal function',
    ILLEGAL_DATA_ADDRESS: 'illegal data address',
    ILLEGAL_DATA_VALUE: 'illegal data value',
    SERVER_DEVICE_FAILURE: 'server device failure',
}

MAX_READ_REGISTERS = 125
MAX_WRITE_REGISTERS = 123
MAX_PDU_SIZE = 253
MBAP_SIZE = 7  # transaction, protocol, length, unit id

_MBAP = struct.Struct('>HHHB')


class ModbusError(ValueError):
    """Malformed or unexpected Modbus frame (the message says what is wrong). For a bad request
    `code` is the exception code a server should answer with (None if no reply fits)."""

    def __init__(self, message, code=None):
        super().__init__(message)
        self.code = code


class ModbusExceptionResponse(ModbusError):
    """The server answered with an exception PDU (function | 0x80, exception code)."""

    def __init__(self, function, code):
        super().__init__(
            'Modbus exception for function 0x%02X: code 0x%02X (%s)'
            % (function, code, EXCEPTION_NAMES.get(code, 'unknown')),
            code,
        )
        self.function = function


@dataclass(frozen=True)
class Frame:
    transaction_id: int
    unit_id: int
    pdu: bytes
    protocol_id: int = 0

    @property
    def function(self):
        return self.pdu[0]


def _u16(value, what):
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value <= 0xFFFF:
        raise ModbusError('%s must be an integer 0..65535, got %r' % (what, value))
    return value


def build_frame(transaction_id, unit_id, pdu):
    """MBAP header + PDU."""
    _u16(transaction_id, 'transaction id')
    if not isinstance(unit_id, int) or not 0 <= unit_id <= 0xFF:
        raise ModbusError('unit id must be 0..255, got %r' % (unit_id,))
    if not 1 <= len(pdu) <= MAX_PDU_SIZE:
        raise ModbusError('PDU must be 1..%d bytes, got %d' % (MAX_PDU_SIZE, len(pdu)))
    return _MBAP.pack(transaction_id, 0, len(pdu) + 1, unit_id) + bytes(pdu)


def parse_frame(buf):
    """Split one frame off the front of `buf`. Returns (Frame, rest), or (None, buf) when more
    bytes are needed. Raises ModbusError when the header cannot be a Modbus TCP header
    (protocol id != 0, length field outside 2..254): the stream cannot be resynchronised."""
    buf = bytes(buf)
    if len(buf) < MBAP_SIZE:
        return None, buf
    tid, proto, length, unit = _MBAP.unpack_from(buf)
    if proto != 0:
        raise ModbusError('protocol id %d in MBAP header (Modbus TCP uses 0)' % proto)
    if not 2 <= length <= MAX_PDU_SIZE + 1:
        raise ModbusError('MBAP length field %d outside 2..%d' % (length, MAX_PDU_SIZE + 1))
    end = 6 + length
    if len(buf) < end:
        return None, buf
    return Frame(tid, unit, buf[MBAP_SIZE:end], proto), buf[end:]


def _check_count(count, limit, what):
    if not isinstance(count, int) or not 1 <= count <= limit:
        raise ModbusError('%s register count must be 1..%d, got %r' % (what, limit, count))


def _registers(values):
    values = list(values)
    for v in values:
        _u16(v, 'register value')
    return values


# --- FC04 Read Input Registers --------------------------------------------------------------


def build_read_input_registers_request(transaction_id, unit_id, address, count):
    _u16(address, 'address')
    _check_count(count, MAX_READ_REGISTERS, 'FC04')
    return build_frame(transaction_id, unit_id, struct.pack('>BHH', FC_READ_INPUT_REGISTERS, address, count))


def parse_read_input_registers_request(pdu):
    """(address, count) from an FC04 request PDU; ModbusError with the exception code to answer
    in `.code` (ILLEGAL_DATA_VALUE for a bad count)."""
    if len(pdu) != 5 or pdu[0] != FC_READ_INPUT_REGISTERS:
        raise _request_error(ILLEGAL_DATA_VALUE, 'FC04 request PDU must be 5 bytes, got %d' % len(pdu))
    _, address, count = struct.unpack('>BHH', pdu)
    if not 1 <= count <= MAX_READ_REGISTERS:
        raise _request_error(ILLEGAL_DATA_VALUE, 'FC04 count %d outside 1..%d' % (count, MAX_READ_REGISTERS))
    return address, count


def build_read_input_registers_response(transaction_id, unit_id, registers):
    regs = _registers(registers)
    _check_count(len(regs), MAX_READ_REGISTERS, 'FC04 response')
    pdu = struct.pack('>BB%dH' % len(regs), FC_READ_INPUT_REGISTERS, 2 * len(regs), *regs)
    return build_frame(transaction_id, unit_id, pdu)


def parse_read_input_registers_response(pdu, expected_count=None):
    """Register values from an FC04 response PDU. Raises ModbusExceptionResponse for an
    exception reply, ModbusError for a malformed one or a count other than expected_count."""
    _raise_if_exception(pdu, FC_READ_INPUT_REGISTERS)
    if len(pdu) < 2 or pdu[0] != FC_READ_INPUT_REGISTERS:
        raise ModbusError('not an FC04 response: %s' % bytes(pdu[:8]).hex())
    nbytes = pdu[1]
    if nbytes % 2 or len(pdu) != 2 + nbytes:
        raise ModbusError('FC04 response byte count %d does not match PDU length %d' % (nbytes, len(pdu)))
    if expected_count is not None and nbytes != 2 * expected_count:
        raise ModbusError('FC04 response carries %d registers, expected %d' % (nbytes // 2, expected_count))
    return list(struct.unpack('>%dH' % (nbytes // 2), pdu[2:]))


# --- FC16 Write Multiple Registers ----------------------------------------------------------


def build_write_multiple_registers_request(transaction_id, unit_id, address, registers):
    _u16(address, 'address')
    regs = _registers(registers)
    _check_count(len(regs), MAX_WRITE_REGISTERS, 'FC16')
    pdu = struct.pack('>BHHB%dH' % len(regs), FC_WRITE_MULTIPLE_REGISTERS, address, len(regs), 2 * len(regs), *regs)
    return build_frame(transaction_id, unit_id, pdu)


def parse_write_multiple_registers_request(pdu):
    """(address, [values]) from an FC16 request PDU; ModbusError with `.code` on a bad one."""
    if len(pdu) < 6 or pdu[0] != FC_WRITE_MULTIPLE_REGISTERS:
        raise _request_error(ILLEGAL_DATA_VALUE, 'FC16 request PDU too short: %d bytes' % len(pdu))
    _, address, count, nbytes = struct.unpack_from('>BHHB', pdu)
    if not 1 <= count <= MAX_WRITE_REGISTERS or nbytes != 2 * count or len(pdu) != 6 + nbytes:
        raise _request_error(
            ILLEGAL_DATA_VALUE,
            'FC16 request inconsistent: count %d, byte count %d, PDU %d bytes' % (count, nbytes, len(pdu)),
        )
    return address, list(struct.unpack_from('>%dH' % count, pdu, 6))


def build_write_multiple_registers_response(transaction_id, unit_id, address, count):
    _u16(address, 'address')
    _check_count(count, MAX_WRITE_REGISTERS, 'FC16 response')
    return build_frame(transaction_id, unit_id, struct.pack('>BHH', FC_WRITE_MULTIPLE_REGISTERS, address, count))


def parse_write_multiple_registers_response(pdu):
    """(address, count) from an FC16 response PDU (exception replies raise)."""
    _raise_if_exception(pdu, FC_WRITE_MULTIPLE_REGISTERS)
    if len(pdu) != 5 or pdu[0] != FC_WRITE_MULTIPLE_REGISTERS:
        raise ModbusError('not an FC16 response: %s' % bytes(pdu[:8]).hex())
    _, address, count = struct.unpack('>BHH', pdu)
    return address, count


# --- exceptions -------------------------------------------------------------------------------


def build_exception_response(transaction_id, unit_id, function, code):
    """Exception reply: function | 0x80, exception code."""
    return build_frame(transaction_id, unit_id, bytes([(function & 0x7F) | EXCEPTION_FLAG, code & 0xFF]))


def _raise_if_exception(pdu, function):
    if len(pdu) >= 1 and pdu[0] == (function | EXCEPTION_FLAG):
        if len(pdu) != 2:
            raise ModbusError('exception response PDU must be 2 bytes, got %d' % len(pdu))
        raise ModbusExceptionResponse(function, pdu[1])


def _request_error(code, text):
    return ModbusError(text, code)


__all__ = [
    'FC_READ_INPUT_REGISTERS',
    'FC_WRITE_MULTIPLE_REGISTERS',
    'EXCEPTION_FLAG',
    'ILLEGAL_FUNCTION',
    'ILLEGAL_DATA_ADDRESS',
    'ILLEGAL_DATA_VALUE',
    'SERVER_DEVICE_FAILURE',
    'MAX_READ_REGISTERS',
    'MAX_WRITE_REGISTERS',
    'MAX_PDU_SIZE',
    'MBAP_SIZE',
    'ModbusError',
    'ModbusExceptionResponse',
    'Frame',
    'build_frame',
    'parse_frame',
    'build_read_input_registers_request',
    'parse_read_input_registers_request',
    'build_read_input_registers_response',
    'parse_read_input_registers_response',
    'build_write_multiple_registers_request',
    'parse_write_multiple_registers_request',
    'build_write_multiple_registers_response',
    'parse_write_multiple_registers_response',
    'build_exception_response',
]
