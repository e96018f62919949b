"""UR realtime / secondary clients against loopback servers written here: partial reads,
truncated and oversized packets, garbage, silence, reconnect, URScript reception."""

import socket
import threading
import time

import pytest

from hand_teleop_common.backoff import Backoff
from hand_teleop_testing.tcp_loopback import LoopbackServer, wait_for
from hand_teleop_ur_driver import ur_protocol as up
from hand_teleop_ur_driver.ur_client import RealtimeClient, SecondaryClient, read_controller_version


class Recorder:
    def __init__(self):
        self.packets, self.errors, self.events = [], [], []
        self.lock = threading.Lock()

    def on_packet(self, pkt, t):
        with self.lock:
            self.packets.append(pkt)

    def on_error(self, text):
        with self.lock:
            self.errors.append(text)

    def on_connection(self, connected, text):
        with self.lock:
            self.events.append(connected)


def make_client(port, rec, **kw):
    kw.setdefault('data_timeout', 0.5)
    return RealtimeClient(
        '127.0.0.1',
        port,
        on_packet=rec.on_packet,
        on_error=rec.on_error,
        on_connection=rec.on_connection,
        connect_timeout=0.5,
        reconnect_min=0.02,
        reconnect_max=0.1,
        **kw,
    )


@pytest.fixture
def cleanup():
    items = []
    yield items
    for it in items:
        (it.stop if hasattr(it, 'stop') else it.close)()


def test_partial_reads_and_script_reception(cleanup):
    def handler(srv, conn, idx):
        stream = b''.join(up.pack_realtime({'time': 0.008 * k, 'q_actual': [k] * 6}) for k in range(1, 4))
        for i in range(0, len(stream), 333):  # chunks straddling packet boundaries
            conn.sendall(stream[i : i + 333])
            time.sleep(0.002)
        srv.recv_into_log(conn, 1.0)

    srv = LoopbackServer(handler)
    rec = Recorder()
    cli = make_client(srv.port, rec)
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: len(rec.packets) == 3)
    assert [p['q_actual'][0] for p in rec.packets] == [1.0, 2.0, 3.0]
    assert cli.connected and rec.events[0] is True
    assert cli.send_script(up.format_speedj([0.1] * 6, 1.0, 0.02))
    assert wait_for(lambda: srv.received.endswith(b'0.020000)\n'))
    assert bytes(srv.received).startswith(b'speedj([0.100000,')


def test_truncated_packet_then_reconnect(cleanup):
    def handler(srv, conn, idx):
        if idx == 0:
            conn.sendall(up.pack_realtime({'time': 1.0})[:500])  # truncated, then closed
            conn.close()
            return
        conn.sendall(up.pack_realtime({'time': 2.0}))
        srv.recv_into_log(conn, 1.0)

    srv = LoopbackServer(handler)
    rec = Recorder()
    cli = make_client(srv.port, rec)
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: rec.packets)
    assert [p['time'] for p in rec.packets] == [2.0]  # the truncated packet never surfaced
    assert cli.connects == 2
    assert any('closed by the controller' in e for e in rec.errors)
    assert rec.events[:3] == [True, False, True]


@pytest.mark.parametrize(
    'garbage',
    [
        b'\x7f\xff\xff\xff' + bytes(100),  # absurd size field (2 GiB)
        b'\x00\x00\x00\x02',  # too small to be a packet
        b'HTTP/1.1 400 Bad Request\r\n\r\n',
    ],
)
def test_garbage_stream_forces_reconnect(cleanup, garbage):
    def handler(srv, conn, idx):
        if idx == 0:
            conn.sendall(garbage)
            srv.recv_into_log(conn, 1.0)
            return
        conn.sendall(up.pack_realtime({'time': 5.0}))
        srv.recv_into_log(conn, 1.0)

    srv = LoopbackServer(handler)
    rec = Recorder()
    cli = make_client(srv.port, rec)
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: rec.packets)
    assert [p['time'] for p in rec.packets] == [5.0]
    assert any('out of sync' in e for e in rec.errors)


def test_unsupported_length_is_dropped_not_fatal(cleanup):
    def handler(srv, conn, idx):
        old = (1044).to_bytes(4, 'big') + bytes(1040)
        conn.sendall(old + up.pack_realtime({'time': 7.0}))
        srv.recv_into_log(conn, 1.0)

    srv = LoopbackServer(handler)
    rec = Recorder()
    cli = make_client(srv.port, rec)
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: rec.packets)
    assert [p['time'] for p in rec.packets] == [7.0] and cli.dropped == 1 and cli.connects == 1
    assert any('1044' in e for e in rec.errors)


def test_silence_triggers_reconnect(cleanup):
    def handler(srv, conn, idx):
        conn.sendall(up.pack_realtime({'time': float(idx)}))
        srv.recv_into_log(conn, 2.0)  # then silent

    srv = LoopbackServer(handler)
    rec = Recorder()
    cli = make_client(srv.port, rec, data_timeout=0.1)
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: cli.connects >= 2)
    assert any('no data for 0.10 s' in e for e in rec.errors)


def test_unreachable_host_reports_and_send_fails(cleanup):
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there
    rec = Recorder()
    cli = make_client(port, rec)
    cleanup.append(cli)
    cli.start()
    assert wait_for(lambda: len(rec.errors) >= 2)
    assert 'unreachable' in rec.errors[0] and 'retrying in' in rec.errors[0]
    assert not cli.connected and cli.send_script('stopj(1)') is False
    assert rec.packets == []


def test_backoff():
    b = Backoff(0.1, 0.5)
    assert [b.next() for _ in range(5)] == [0.1, 0.2, 0.4, 0.5, 0.5]
    b.reset()
    assert b.next() == 0.1
    with pytest.raises(ValueError):
        Backoff(1.0, 0.5)


def _state():
    return up.pack_state_message(up.ROBOT_MODE_DATA_RUNNING, [{'q_actual': 0.5}] * 6, {}, {}, {'x': 0.3})


def test_secondary_client_and_version(cleanup):
    version = up.pack_version_message(3, 4, 5, 0, up.SOFTWARE_BUILD_DATE)

    def handler(srv, conn, idx):
        stream = version + _state() + _state()
        for i in range(0, len(stream), 50):
            conn.sendall(stream[i : i + 50])
        srv.recv_into_log(conn, 1.0)

    srv = LoopbackServer(handler)
    got = []
    cli = SecondaryClient(
        '127.0.0.1', srv.port, on_message=lambda m, t: got.append(m['type']), reconnect_min=0.02, reconnect_max=0.1
    )
    cleanup += [cli, srv]
    cli.start()
    assert wait_for(lambda: len(got) == 3)
    assert got == [20, 16, 16]
    assert cli.robot_mode_data['robot_mode'] == 7 and cli.version['minor'] == 4
    v = read_controller_version('127.0.0.1', srv.port, timeout=1.0)
    assert (v['major'], v['minor'], v['bugfix']) == (3, 4, 5)


def test_read_version_timeout(cleanup):
    srv = LoopbackServer(lambda srv, conn, idx: srv.recv_into_log(conn, 1.0))
    cleanup.append(srv)
    with pytest.raises(TimeoutError):
        read_controller_version('127.0.0.1', srv.port, timeout=0.1)
