"""Byte-exact tests of the UR codec against reference/ur_controller.md (§1.2 offsets, §2.3 sizes,
§2.7 minimal stream). The expected offsets and bytes below are typed in from the reference, not
computed from the module's field table."""

import math
import struct

import pytest

from hand_teleop_ur_driver import ur_protocol as up

# reference/ur_controller.md §1.2: (offset, field, doubles), software 3.2-3.4.
DOC_RT_TABLE = [
    (4, 'time', 1),
    (12, 'q_target', 6),
    (60, 'qd_target', 6),
    (108, 'qdd_target', 6),
    (156, 'i_target', 6),
    (204, 'm_target', 6),
    (252, 'q_actual', 6),
    (300, 'qd_actual', 6),
    (348, 'i_actual', 6),
    (396, 'i_control', 6),
    (444, 'tool_vector_actual', 6),
    (492, 'tcp_speed_actual', 6),
    (540, 'tcp_force', 6),
    (588, 'tool_vector_target', 6),
    (636, 'tcp_speed_target', 6),
    (684, 'digital_input_bits', 1),
    (692, 'motor_temperatures', 6),
    (740, 'controller_timer', 1),
    (748, 'test_value', 1),
    (756, 'robot_mode', 1),
    (764, 'joint_modes', 6),
    (812, 'safety_mode', 1),
    (820, 'reserved_820', 6),
    (868, 'tool_accelerometer_values', 3),
    (892, 'reserved_892', 6),
    (940, 'speed_scaling', 1),
    (948, 'linear_momentum_norm', 1),
    (956, 'reserved_956', 2),
    (972, 'v_main', 1),
    (980, 'v_robot', 1),
    (988, 'i_robot', 1),
    (996, 'v_actual', 6),
    (1044, 'digital_outputs', 1),
    (1052, 'program_state', 1),
]
# idx column of §1.2 (python-urx flat indexing) for a few fields.
DOC_RT_IDX = {
    'time': 0,
    'q_target': 1,
    'q_actual': 31,
    'qd_actual': 37,
    'i_actual': 43,
    'tool_vector_actual': 55,
    'robot_mode': 94,
    'joint_modes': 95,
    'safety_mode': 101,
    'v_actual': 124,
    'digital_outputs': 130,
    'program_state': 131,
}


def distinct_values():
    """A different value in every double of the packet: field k, element j -> 1000*k + j + 0.25."""
    vals = {}
    for k, (_, name, n) in enumerate(DOC_RT_TABLE):
        v = [1000.0 * k + j + 0.25 for j in range(n)]
        vals[name] = v[0] if n == 1 else v
    return vals


def test_rt_sizes_match_reference():
    assert up.RT_PACKET_SIZE == 1060
    assert up.RT_NUM_DOUBLES == 132
    assert up.SOFTWARE_VERSION[:2] == (3, 4)
    assert [name for name, _ in up.RT_FIELDS] == [name for _, name, _ in DOC_RT_TABLE]
    assert [n for _, n in up.RT_FIELDS] == [n for _, _, n in DOC_RT_TABLE]
    assert up.RT_OFFSETS == {name: off for off, name, _ in DOC_RT_TABLE}


def test_rt_pack_puts_every_field_at_its_documented_offset():
    pkt = up.pack_realtime(distinct_values())
    assert len(pkt) == 1060
    assert pkt[:4] == b'\x00\x00\x04\x24'  # 1060, big-endian int32
    for k, (off, name, n) in enumerate(DOC_RT_TABLE):
        for j in range(n):
            got = struct.unpack_from('>d', pkt, off + 8 * j)[0]
            assert got == 1000.0 * k + j + 0.25, (name, j)


def test_rt_flat_index_matches_reference_idx_column():
    pkt = up.pack_realtime(distinct_values())
    flat = struct.unpack('>132d', pkt[4:])
    names = [name for _, name, _ in DOC_RT_TABLE]
    for name, idx in DOC_RT_IDX.items():
        assert flat[idx] == 1000.0 * names.index(name) + 0.25, name


def test_rt_known_bytes_of_one_double():
    # time = 1.0 -> 3FF0000000000000 at offset 4; q_actual[0] = -0.5 -> BFE0000000000000 at 252.
    pkt = up.pack_realtime({'time': 1.0, 'q_actual': [-0.5, 0, 0, 0, 0, 0], 'robot_mode': 7.0})
    assert pkt[4:12] == bytes.fromhex('3ff0000000000000')
    assert pkt[252:260] == bytes.fromhex('bfe0000000000000')
    assert pkt[756:764] == bytes.fromhex('401c000000000000')  # 7.0
    assert pkt[12:252] == bytes(240)  # missing fields are 0.0


def test_rt_unpack_reads_documented_offsets():
    raw = bytearray(1060)
    raw[0:4] = (1060).to_bytes(4, 'big')
    struct.pack_into('>d', raw, 4, 12.5)
    struct.pack_into('>6d', raw, 252, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    struct.pack_into('>6d', raw, 300, -1, -2, -3, -4, -5, -6)
    struct.pack_into('>6d', raw, 444, 0.4, 0.1, 0.3, 3.1, 0.0, 0.0)
    struct.pack_into('>d', raw, 756, 7.0)
    struct.pack_into('>d', raw, 1052, 2.0)
    d = up.unpack_realtime(bytes(raw))
    assert d['time'] == 12.5
    assert d['q_actual'] == (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    assert d['qd_actual'] == (-1, -2, -3, -4, -5, -6)
    assert d['tool_vector_actual'] == (0.4, 0.1, 0.3, 3.1, 0.0, 0.0)
    assert d['robot_mode'] == 7.0
    assert d['program_state'] == 2.0
    assert d['message_size'] == 1060


@pytest.mark.parametrize('size', [1108, 1116, 1140])
def test_rt_unpack_accepts_longer_3x_packets_by_prefix(size):
    raw = bytearray(size)
    raw[0:4] = size.to_bytes(4, 'big')
    struct.pack_into('>d', raw, 252, 1.5)
    assert up.unpack_realtime(bytes(raw))['q_actual'][0] == 1.5


def test_rt_unpack_rejects_bad_lengths():
    good = up.pack_realtime({})
    with pytest.raises(ValueError, match='size field says 1060'):
        up.unpack_realtime(good[:-1])
    with pytest.raises(ValueError, match='size field says 1060'):
        up.unpack_realtime(good + b'\x00')
    with pytest.raises(ValueError, match='truncated'):
        up.unpack_realtime(b'\x00\x00')
    old = (1044).to_bytes(4, 'big') + bytes(1040)  # 3.0-3.1 packet
    with pytest.raises(ValueError, match='not a CB3 3.2\\+ packet'):
        up.unpack_realtime(old)


def test_rt_pack_rejects_wrong_shapes():
    with pytest.raises(ValueError, match='q_actual'):
        up.pack_realtime({'q_actual': [0.0] * 5})
    with pytest.raises(ValueError, match='unknown'):
        up.pack_realtime({'q_actul': [0.0] * 6})


def test_rt_stream_decoder_reassembles_partial_reads():
    p1 = up.pack_realtime({'time': 1.0})
    p2 = up.pack_realtime({'time': 2.0})
    stream = p1 + p2
    dec = up.RealtimeStreamDecoder()
    got = []
    for i in range(0, len(stream), 7):  # 7-byte reads straddle every boundary
        got += dec.feed(stream[i : i + 7])
    assert [d['time'] for d in got] == [1.0, 2.0]
    assert dec.buffered == 0
    # Two packets in one read, then a split of the size field itself.
    dec2 = up.RealtimeStreamDecoder()
    assert len(dec2.feed(stream + p1[:2])) == 2
    assert dec2.feed(p1[2:])[0]['time'] == 1.0


def test_rt_stream_decoder_skips_unsupported_and_rejects_absurd():
    dec = up.RealtimeStreamDecoder()
    old = (1044).to_bytes(4, 'big') + bytes(1040)
    out = dec.feed(old + up.pack_realtime({'time': 3.0}))
    assert [d['time'] for d in out] == [3.0]
    assert dec.dropped == 1 and '1044' in dec.last_error
    with pytest.raises(up.FramingError, match='out of sync'):
        dec.feed(b'\x7f\xff\xff\xff' + bytes(20))
    assert dec.buffered == 0
    with pytest.raises(up.FramingError):
        up.RealtimeStreamDecoder().feed(b'\x00\x00\x00\x03')


# --- primary / secondary ---------------------------------------------------------------------


def test_state_message_sizes_match_reference():
    assert up.ROBOT_MODE_DATA_SIZE == 46
    assert up.JOINT_DATA_SIZE == 251
    assert up.TOOL_DATA_SIZE == 37
    assert up.MASTERBOARD_DATA_SIZE == 74
    assert up.CARTESIAN_INFO_SIZE == 101
    assert up.STATE_MESSAGE_SIZE == 514


def _running_state():
    joints = [
        {
            'q_actual': 0.1 * (i + 1),
            'q_target': -0.1 * (i + 1),
            'qd_actual': 0.5,
            'i_actual': 1.5,
            'v_actual': 48.0,
            't_motor': 30.0,
            't_micro': 35.0,
            'joint_mode': 253,
        }
        for i in range(6)
    ]
    cart = {'x': 0.5, 'y': -0.25, 'z': 0.125, 'rx': 3.0, 'ry': 0.0, 'rz': 0.0}
    rmd = dict(up.ROBOT_MODE_DATA_RUNNING, timestamp=0x0102030405060708)
    return up.pack_state_message(rmd, joints, {}, {'safety_mode': 1}, cart)


def test_state_message_bytes():
    msg = _running_state()
    assert len(msg) == 514
    assert msg[:5] == bytes.fromhex('0000020210')  # 514, type 16
    # RobotModeData: size 46, subtype 0, uint64 timestamp, 7 bools, robotMode 7, controlMode 0,
    # three doubles 1.0.
    assert msg[5:51] == bytes.fromhex('0000002e000102030405060708010101000000000700' + '3ff0000000000000' * 3)
    # JointData: size 251, subtype 1; joint 0 = q_actual 0.1, q_target -0.1, qd 0.5, then floats.
    j = msg[51 : 51 + 251]
    assert j[:5] == bytes.fromhex('000000fb01')
    assert j[5:29] == struct.pack('>ddd', 0.1, -0.1, 0.5)
    assert j[29:45] == bytes.fromhex('3fc000004240000041f00000420c0000')  # 1.5 48 30 35
    assert j[45] == 253
    assert j[5 + 41 * 5 : 5 + 41 * 5 + 8] == struct.pack('>d', 0.6000000000000001)  # joint 6 q_actual
    # ToolData: size 37, subtype 2, all zero.
    t = msg[302:339]
    assert t == bytes.fromhex('0000002502') + bytes(32)
    # MasterboardData: size 74, subtype 3; safety_mode byte at body offset 60 (4+4+1+1+8+8+1+1+8+8+16).
    m = msg[339:413]
    assert m[:5] == bytes.fromhex('0000004a03')
    assert m[5 + 60] == 1 and m[5 : 5 + 60] == bytes(60)
    assert m[5 + 61 :] == bytes(8)  # reduced, euromap flag, uint32 internal, 2 x uint8
    # CartesianInfo: size 101, subtype 4, 12 doubles.
    c = msg[413:514]
    assert c[:5] == bytes.fromhex('0000006504')
    assert c[5:13] == bytes.fromhex('3fe0000000000000')  # x = 0.5
    assert c[13:21] == bytes.fromhex('bfd0000000000000')  # y = -0.25
    assert c[29:37] == bytes.fromhex('4008000000000000')  # rx = 3.0
    assert c[53:] == bytes(48)  # tcp offset zero


def test_state_message_decodes():
    d = up.unpack_state_message(_running_state())
    rmd = d['robot_mode_data']
    assert rmd['robot_mode'] == 7 and rmd['is_real_robot_enabled'] is True
    assert rmd['is_protective_stopped'] is False and rmd['speed_scaling'] == 1.0
    assert rmd['timestamp'] == 0x0102030405060708
    assert [round(jd['q_actual'], 9) for jd in d['joint_data']] == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert d['joint_data'][0]['joint_mode'] == 253
    assert d['cartesian_info']['y'] == -0.25
    assert d['masterboard_data']['safety_mode'] == 1
    assert d['unknown_subtypes'] == []


def test_state_message_rejects_wrong_subpackage_size_and_skips_unknown():
    msg = bytearray(_running_state())
    # A 47-byte RobotModeData (3.5+) is not the claimed 3.4 layout.
    bad = bytes(msg[:5]) + bytes.fromhex('0000002f00') + bytes(msg[10:51]) + b'\x00' + bytes(msg[51:])
    bad = (len(bad)).to_bytes(4, 'big') + bad[4:]
    with pytest.raises(ValueError, match='RobotModeData sub-package is 47 bytes, expected 46'):
        up.unpack_state_message(bad)
    # An unknown subtype 9 of 9 bytes is skipped.
    extra = bytes(msg) + bytes.fromhex('0000000909') + b'abcd'
    extra = len(extra).to_bytes(4, 'big') + extra[4:]
    d = up.unpack_state_message(extra)
    assert d['unknown_subtypes'] == [9] and 'cartesian_info' in d
    # A sub-package that claims to run past the end.
    over = bytearray(msg)
    over[413:417] = (200).to_bytes(4, 'big')
    with pytest.raises(ValueError, match='outside the message'):
        up.unpack_state_message(bytes(over))


def test_version_message_bytes():
    msg = up.pack_version_message(3, 4, 5, 123, '01-01-2018, 00:00:00')
    assert len(msg) == 55  # reference §2.7: 55 bytes with a 20-character date
    assert msg == (
        bytes.fromhex('00000037140000000000000000000309')
        + b'URControl'
        + bytes.fromhex('0304000000050000007b')
        + b'01-01-2018, 00:00:00'
    )
    d = up.unpack_primary_message(msg)
    assert (d['major'], d['minor'], d['bugfix'], d['build']) == (3, 4, 5, 123)
    assert d['project_name'] == 'URControl' and d['build_date'] == '01-01-2018, 00:00:00'


def test_primary_stream_decoder():
    v = up.pack_version_message(3, 4, 5, 0, up.SOFTWARE_BUILD_DATE)
    s = _running_state()
    other = bytes.fromhex('0000000819') + b'xyz'  # type 25, passed through
    stream = v + s + other + s
    dec = up.PrimaryStreamDecoder()
    got = []
    for i in range(0, len(stream), 13):
        got += dec.feed(stream[i : i + 13])
    assert [m['type'] for m in got] == [20, 16, 25, 16]
    assert got[2]['body'] == b'xyz'
    # A corrupt (but well-framed) state message is dropped, the next one still decodes.
    corrupt = bytearray(s)
    corrupt[5:9] = (45).to_bytes(4, 'big')
    out = dec.feed(bytes(corrupt) + s)
    assert len(out) == 1 and dec.dropped == 1
    with pytest.raises(up.FramingError):
        dec.feed(b'\x00\x10\x00\x00\x10')  # 1 MiB message


# --- URScript ----------------------------------------------------------------------------------


def test_format_speedj_exact():
    assert (
        up.format_speedj([0.1, -0.2, 0, 0, 0, 1.5], 1.4, 0.008)
        == 'speedj([0.100000,-0.200000,0.000000,0.000000,0.000000,1.500000],1.400000,0.008000)\n'
    )


def test_format_stopj_servoj_movej_exact():
    assert up.format_stopj(10) == 'stopj(10.000000)\n'
    assert (
        up.format_servoj([0] * 6, t=0.008, lookahead_time=0.03, gain=300)
        == 'servoj([' + ','.join(['0.000000'] * 6) + '],0.000000,0.000000,0.008000,0.030000,300.000000)\n'
    )
    q0 = [-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324]
    assert (
        up.format_movej(q0, a=1.0, v=0.5)
        == 'movej([-0.126900,-1.331700,2.391900,-1.110900,1.545200,0.132400],1.000000,0.500000,0.000000,0.000000)\n'
    )
    assert up.format_program('home', [up.format_movej(q0)]) == 'def home():\n  ' + up.format_movej(q0) + 'end\n'


@pytest.mark.parametrize(
    'qd,a,t',
    [
        ([0.1] * 5, 1.0, 0.008),
        ([math.nan] + [0.0] * 5, 1.0, 0.008),
        ([0.0] * 6, 0.0, 0.008),
        ([0.0] * 6, math.inf, 0.008),
        ([0.0] * 6, 1.0, -0.1),
    ],
)
def test_format_speedj_rejects_bad_input(qd, a, t):
    with pytest.raises(ValueError):
        up.format_speedj(qd, a, t)


def test_format_servoj_rejects_out_of_range():
    with pytest.raises(ValueError, match='lookahead'):
        up.format_servoj([0] * 6, lookahead_time=0.5)
    with pytest.raises(ValueError, match='gain'):
        up.format_servoj([0] * 6, gain=50)


def test_tool_vector_to_pose():
    pos, q = up.tool_vector_to_pose([0.1, 0.2, 0.3, 0.0, 0.0, 0.0])
    assert pos == (0.1, 0.2, 0.3) and q == (0.0, 0.0, 0.0, 1.0)
    _, q = up.tool_vector_to_pose([0, 0, 0, math.pi, 0, 0])  # 180 deg about x
    assert q == pytest.approx((1.0, 0.0, 0.0, 0.0), abs=1e-12)
    _, q = up.tool_vector_to_pose([0, 0, 0, 0, 0, math.pi / 2])  # 90 deg about z
    assert q == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)), abs=1e-12)
