"""Modbus TCP / Robotiq client against loopback servers written here: normal FC04/FC16 exchange,
stale transaction ids, wrong unit id, exception replies, garbage, silence, reconnect back-off."""

import socket
import time

import pytest

from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rq
from hand_teleop_gripper.gripper_client import GripperConnectionError, GripperTimeout, RobotiqGripperClient
from hand_teleop_testing.tcp_loopback import LoopbackServer


def modbus_handler(behaviour):
    """Server answering requests; behaviour(frame, idx) may return bytes to send instead, or
    None to answer normally (FC04 -> status registers, FC16 -> store and confirm)."""

    def handler(srv, conn, idx):
        buf = b''
        conn.settimeout(2.0)
        while True:
            data = conn.recv(4096)
            if not data:
                return
            buf += data
            while True:
                frame, buf = mb.parse_frame(buf)
                if frame is None:
                    break
                srv.requests.append(frame)
                special = behaviour(frame, idx)
                if special == 'close':
                    conn.close()
                    return
                if special is not None:
                    if special:
                        conn.sendall(special)
                    continue
                if frame.function == mb.FC_READ_INPUT_REGISTERS:
                    addr, count = mb.parse_read_input_registers_request(frame.pdu)
                    conn.sendall(
                        mb.build_read_input_registers_response(
                            frame.transaction_id, frame.unit_id, srv.status[addr : addr + count]
                        )
                    )
                else:
                    addr, regs = mb.parse_write_multiple_registers_request(frame.pdu)
                    srv.written.append(regs)
                    conn.sendall(
                        mb.build_write_multiple_registers_response(frame.transaction_id, frame.unit_id, addr, len(regs))
                    )

    return handler


def make_server(behaviour=lambda f, i: None):
    srv = LoopbackServer(modbus_handler(behaviour))
    srv.requests, srv.written = [], []
    srv.status = rq.status_to_registers(
        {'gACT': 1, 'gIMC': 3, 'gGTO': 1, 'gSTA': 2, 'gDTA': 2, 'gPRA': 255, 'gPOA': 188}
    )
    return srv


@pytest.fixture
def servers():
    items = []
    yield items
    for it in items:
        it.close()


def client(port, **kw):
    kw.setdefault('timeout', 0.2)
    return RobotiqGripperClient('127.0.0.1', port, unit_id=2, reconnect_min=0.05, reconnect_max=0.2, **kw)


def test_read_status_and_write_command(servers):
    srv = make_server()
    servers.append(srv)
    c = client(srv.port)
    s = c.read_status()
    assert (s['gACT'], s['gIMC'], s['gSTA'], s['gDTA'], s['gPOA']) == (1, 3, 2, 2, 188)
    c.write_command({'rACT': 1, 'rGTO': 1, 'rPRA': 255, 'rSPA': 255, 'rFRA': 255})
    assert srv.written == [[0x0900, 0x00FF, 0xFFFF, 0, 0, 0, 0, 0]]
    f1, f2 = srv.requests
    assert f1.pdu == bytes.fromhex('0400000008') and f1.unit_id == 2
    assert f2.transaction_id == (f1.transaction_id + 1) & 0xFFFF
    c.close()


def test_stale_reply_is_skipped(servers):
    def behaviour(frame, idx):
        if frame.function == mb.FC_READ_INPUT_REGISTERS:  # an old reply first, then the right one
            old = mb.build_read_input_registers_response((frame.transaction_id - 1) & 0xFFFF, 2, [0] * 8)
            good = mb.build_read_input_registers_response(frame.transaction_id, 2, [0x3100] + [0] * 7)
            return old + good
        return None

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port)
    assert c.read_status()['gIMC'] == 3
    assert c.stale_replies == 1
    c.close()


def test_exception_reply_raises_but_keeps_connection(servers):
    def behaviour(frame, idx):
        if frame.function == mb.FC_WRITE_MULTIPLE_REGISTERS:
            return mb.build_exception_response(frame.transaction_id, 2, frame.function, mb.ILLEGAL_DATA_ADDRESS)
        return None

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port)
    with pytest.raises(mb.ModbusExceptionResponse) as ei:
        c.write_command({'rACT': 1})
    assert ei.value.code == 2
    assert c.connected and c.read_status()['gACT'] == 1
    c.close()


@pytest.mark.parametrize(
    'reply,match',
    [
        (b'\x00\x01\x00\x07\x00\x06\x02\x04\x00\x00\x00\x08', 'garbage'),  # protocol id 7
        (None, 'unit id 9'),
    ],
)
def test_bad_replies_close_connection(servers, reply, match):
    def behaviour(frame, idx):
        if reply is None:
            return mb.build_read_input_registers_response(frame.transaction_id, 9, [0] * 8)
        return reply

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port)
    with pytest.raises(GripperConnectionError, match=match):
        c.read_status()
    assert not c.connected


def test_wrong_register_count_rejected(servers):
    def behaviour(frame, idx):
        return mb.build_read_input_registers_response(frame.transaction_id, 2, [0] * 4)

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port)
    with pytest.raises(mb.ModbusError, match='expected 8'):
        c.read_status()
    c.close()


def test_no_reply_times_out_then_reconnects_after_backoff(servers):
    def behaviour(frame, idx):
        return b'' if idx == 0 else None  # first connection never answers

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port, timeout=0.1, max_timeouts=2)
    t0 = time.monotonic()
    with pytest.raises(GripperTimeout, match='no reply within'):
        c.read_status()
    assert 0.09 <= time.monotonic() - t0 < 1.0 and c.connected  # first timeout keeps the socket
    t0 = time.monotonic()
    with pytest.raises(GripperConnectionError, match='2 requests in a row'):
        c.read_status()
    assert not c.connected
    assert 0.09 <= time.monotonic() - t0 < 1.0
    with pytest.raises(GripperConnectionError, match='next attempt in'):  # fail fast during back-off
        c.read_status()
    time.sleep(0.06)
    assert c.read_status()['gACT'] == 1
    assert c.connects == 2 and srv.connections == 2
    c.close()


def test_server_closes_mid_request(servers):
    srv = make_server(lambda frame, idx: 'close' if idx == 0 else None)
    servers.append(srv)
    c = client(srv.port)
    with pytest.raises(GripperConnectionError, match='closed by the gripper'):
        c.read_status()
    time.sleep(0.06)
    assert c.read_status()['gIMC'] == 3
    c.close()


def test_unreachable(servers):
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    c = client(port)
    with pytest.raises(GripperConnectionError, match='unreachable'):
        c.read_status()
    with pytest.raises(GripperConnectionError, match='next attempt'):
        c.write_command({'rACT': 1})


def test_out_of_range_command_is_not_sent(servers):
    srv = make_server()
    servers.append(srv)
    c = client(srv.port)
    with pytest.raises(ValueError):
        c.write_command({'rMOD': 7})
    assert srv.requests == []
    c.close()


def test_late_reply_after_timeout_is_skipped(servers):
    def behaviour(frame, idx):
        if frame.transaction_id == 1:
            time.sleep(0.15)  # answer the first request too late
        return None

    srv = make_server(behaviour)
    servers.append(srv)
    c = client(srv.port, timeout=0.1)
    with pytest.raises(GripperTimeout):
        c.read_status()
    time.sleep(0.1)  # the late reply to request 1 is now in the socket
    assert c.read_status()['gIMC'] == 3
    assert c.stale_replies == 1 and c.connects == 1
    c.close()
