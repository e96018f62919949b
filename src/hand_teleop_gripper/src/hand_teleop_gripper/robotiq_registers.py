"""Robotiq 3-finger (S-Model) register codec (no sockets, no ROS), reference leap_and_robotiq.md §4.3.

Command (robot output, written with FC16 at register 0): 16 bytes = 8 registers, byte 0 in the
high half of register 0.
  b0 = rACT | rMOD<<1 | rGTO<<3 | rATR<<4;  b1 = rGLV | rICF<<2 | rICS<<3;  b2 = 0 (reserved);
  b3..b14 = rPRA rSPA rFRA rPRB rSPB rFRB rPRC rSPC rFRC rPRS rSPS rFRS;  b15 = 0 (padding).
Status (robot input, read with FC04 at register 0): 16 bytes = 8 registers.
  b0 = gACT | gMOD<<1 | gGTO<<3 | gIMC<<4 | gSTA<<6;  b1 = gDTA | gDTB<<2 | gDTC<<4 | gDTS<<6;
  b2 = gFLT;  b3..b14 = gPRA gPOA gCUA gPRB gPOB gCUB gPRC gPOC gCUC gPRS gPOS gCUS;  b15 unused.
Dict keys are the field names of hand_teleop_msgs/SModel_robot_output and SModel_robot_input.
"""

DEFAULT_PORT = 502
DEFAULT_UNIT_ID = 2  # RQman14 §4.8.1; the gripper does not filter on it
COMMAND_REGISTER_ADDRESS = 0x0000
STATUS_REGISTER_ADDRESS = 0x0000
REGISTER_COUNT = 8
BYTE_COUNT = 16

COMMAND_FIELDS = (
    'rACT',
    'rMOD',
    'rGTO',
    'rATR',
    'rGLV',
    'rICF',
    'rICS',
    'rPRA',
    'rSPA',
    'rFRA',
    'rPRB',
    'rSPB',
    'rFRB',
    'rPRC',
    'rSPC',
    'rFRC',
    'rPRS',
    'rSPS',
    'rFRS',
)
STATUS_FIELDS = (
    'gACT',
    'gMOD',
    'gGTO',
    'gIMC',
    'gSTA',
    'gDTA',
    'gDTB',
    'gDTC',
    'gDTS',
    'gFLT',
    'gPRA',
    'gPOA',
    'gCUA',
    'gPRB',
    'gPOB',
    'gCUB',
    'gPRC',
    'gPOC',
    'gCUC',
    'gPRS',
    'gPOS',
    'gCUS',
)

# (byte index, bit shift, bit width) of the bit fields; the rest are whole bytes.
_COMMAND_BITS = {
    'rACT': (0, 0, 1),
    'rMOD': (0, 1, 2),
    'rGTO': (0, 3, 1),
    'rATR': (0, 4, 1),
    'rGLV': (1, 0, 1),
    'rICF': (1, 2, 1),
    'rICS': (1, 3, 1),
}
_COMMAND_BYTES = (
    'rPRA',
    'rSPA',
    'rFRA',
    'rPRB',
    'rSPB',
    'rFRB',
    'rPRC',
    'rSPC',
    'rFRC',
    'rPRS',
    'rSPS',
    'rFRS',
)  # b3..b14
_STATUS_BITS = {
    'gACT': (0, 0, 1),
    'gMOD': (0, 1, 2),
    'gGTO': (0, 3, 1),
    'gIMC': (0, 4, 2),
    'gSTA': (0, 6, 2),
    'gDTA': (1, 0, 2),
    'gDTB': (1, 2, 2),
    'gDTC': (1, 4, 2),
    'gDTS': (1, 6, 2),
    'gFLT': (2, 0, 8),
}
_STATUS_BYTES = (
    'gPRA',
    'gPOA',
    'gCUA',
    'gPRB',
    'gPOB',
    'gCUB',
    'gPRC',
    'gPOC',
    'gCUC',
    'gPRS',
    'gPOS',
    'gCUS',
)  # b3..b14

# Fault codes (gFLT).
FAULT_NONE = 0x00
FAULT_ACTIVATION_PENDING = 0x05  # action delayed, (re)activation must finish first
FAULT_MODE_CHANGE_PENDING = 0x06  # action delayed, mode change must finish first
FAULT_NOT_ACTIVATED = 0x07  # activation bit must be set first
FAULT_AUTOMATIC_RELEASE_DONE = 0x0F

# gIMC values.
IMC_RESET = 0
IMC_ACTIVATING = 1
IMC_MODE_CHANGE = 2
IMC_READY = 3


def _field_max(bits, name):
    return (1 << bits[name][2]) - 1 if name in bits else 255


def _pack(d, fields, bits, byte_fields, what):
    unknown = sorted(set(d) - set(fields))
    if unknown:
        raise ValueError('unknown %s field(s) %s' % (what, unknown))
    out = bytearray(BYTE_COUNT)
    for name in fields:
        v = d.get(name, 0)
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError('%s field %s must be an integer, got %r' % (what, name, v))
        hi = _field_max(bits, name)
        if not 0 <= v <= hi:
            raise ValueError('%s field %s must be 0..%d, got %d' % (what, name, hi, v))
        if name in bits:
            byte, shift, _ = bits[name]
            out[byte] |= v << shift
        else:
            out[3 + byte_fields.index(name)] = v
    return bytes(out)


def _unpack(data, fields, bits, byte_fields, what):
    data = bytes(data)
    if len(data) != BYTE_COUNT:
        raise ValueError('%s must be %d bytes, got %d' % (what, BYTE_COUNT, len(data)))
    out = {}
    for name in fields:
        if name in bits:
            byte, shift, width = bits[name]
            out[name] = (data[byte] >> shift) & ((1 << width) - 1)
        else:
            out[name] = data[3 + byte_fields.index(name)]
    return out


def pack_command(cmd):
    """16 command bytes from a dict of SModel_robot_output fields (missing -> 0). Out-of-range
    values raise ValueError (use clamp_command first to mirror the ROS node's verifyCommand)."""
    return _pack(cmd, COMMAND_FIELDS, _COMMAND_BITS, _COMMAND_BYTES, 'command')


def unpack_command(data):
    """Dict of SModel_robot_output fields from 16 command bytes (reserved bits ignored)."""
    return _unpack(data, COMMAND_FIELDS, _COMMAND_BITS, _COMMAND_BYTES, 'command')


def pack_status(status):
    """16 status bytes from a dict of SModel_robot_input fields (missing -> 0)."""
    return _pack(status, STATUS_FIELDS, _STATUS_BITS, _STATUS_BYTES, 'status')


def unpack_status(data):
    """Dict of SModel_robot_input fields from 16 status bytes."""
    return _unpack(data, STATUS_FIELDS, _STATUS_BITS, _STATUS_BYTES, 'status')


def fingers_together(mode, position, speed, force):
    """Command registers of an activated gripper moving fingers A, B and C as one (rGTO=1, no
    individual finger or scissor control, scissor registers 0)."""
    cmd = {name: 0 for name in COMMAND_FIELDS}
    cmd.update(rACT=1, rMOD=mode, rGTO=1)
    for f in 'ABC':
        cmd.update({'rPR' + f: position, 'rSP' + f: speed, 'rFR' + f: force})
    return cmd


def clamp_command(cmd):
    """Copy of `cmd` with every field clamped into its range (like baseSModel.verifyCommand)."""
    out = {}
    for name in COMMAND_FIELDS:
        v = int(cmd.get(name, 0))
        out[name] = min(max(v, 0), _field_max(_COMMAND_BITS, name))
    return out


def bytes_to_registers(data):
    """Big-endian 16-bit registers, byte 2i in the high half of register i."""
    data = bytes(data)
    if len(data) % 2:
        raise ValueError('register data must have an even length, got %d' % len(data))
    return [(data[i] << 8) | data[i + 1] for i in range(0, len(data), 2)]


def registers_to_bytes(registers):
    out = bytearray()
    for r in registers:
        if not isinstance(r, int) or not 0 <= r <= 0xFFFF:
            raise ValueError('register value must be 0..65535, got %r' % (r,))
        out += bytes((r >> 8, r & 0xFF))
    return bytes(out)


def command_to_registers(cmd):
    return bytes_to_registers(pack_command(cmd))


def registers_to_command(registers):
    return unpack_command(registers_to_bytes(registers))


def status_to_registers(status):
    return bytes_to_registers(pack_status(status))


def registers_to_status(registers):
    return unpack_status(registers_to_bytes(registers))


__all__ = [
    'fingers_together',
    'DEFAULT_PORT',
    'DEFAULT_UNIT_ID',
    'COMMAND_REGISTER_ADDRESS',
    'STATUS_REGISTER_ADDRESS',
    'REGISTER_COUNT',
    'BYTE_COUNT',
    'COMMAND_FIELDS',
    'STATUS_FIELDS',
    'FAULT_NONE',
    'FAULT_ACTIVATION_PENDING',
    'FAULT_MODE_CHANGE_PENDING',
    'FAULT_NOT_ACTIVATED',
    'FAULT_AUTOMATIC_RELEASE_DONE',
    'IMC_RESET',
    'IMC_ACTIVATING',
    'IMC_MODE_CHANGE',
    'IMC_READY',
    'pack_command',
    'unpack_command',
    'pack_status',
    'unpack_status',
    'clamp_command',
    'bytes_to_registers',
    'registers_to_bytes',
    'command_to_registers',
    'registers_to_command',
    'status_to_registers',
    'registers_to_status',
]
