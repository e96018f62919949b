"""UR controller TCP clients (stdlib sockets, no ROS): the realtime interface (port 30003: 125 Hz
state packets in, URScript lines out) and an optional secondary-interface reader (30002).

Each client owns one background thread that connects, reads, reassembles length-prefixed packets
(ur_protocol decoders), and on any error (refused connection, timeout, silence longer than
`data_timeout`, out-of-sync stream) closes the socket and reconnects with exponential back-off.
Callbacks run in that thread; they must be quick and must not raise (exceptions are caught and
reported through `on_error`).
"""

import socket
import threading
import time

from hand_teleop_common.backoff import Backoff
from hand_teleop_ur_driver import ur_protocol as up


def _tune_socket(sock):
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    if hasattr(socket, 'TCP_QUICKACK'):
        try:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_QUICKACK, 1)
        except OSError:
            pass


class _StreamClient:
    """Connect/read/reconnect loop shared by the realtime and secondary clients."""

    name = 'UR stream'

    def __init__(
        self,
        host,
        port,
        connect_timeout=1.0,
        data_timeout=0.5,
        reconnect_min=0.1,
        reconnect_max=2.0,
        on_error=None,
        on_connection=None,
    ):
        if connect_timeout <= 0 or data_timeout <= 0:
            raise ValueError('connect_timeout and data_timeout must be > 0')
        self.host, self.port = host, int(port)
        self.connect_timeout = connect_timeout
        self.data_timeout = data_timeout
        self._backoff = Backoff(reconnect_min, reconnect_max)
        self._on_error = on_error or (lambda text: None)
        self._on_connection = on_connection or (lambda connected, text: None)
        self._sock = None
        self._sock_lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        self.connects = 0  # successful connections so far
        self.dropped = 0  # well-framed packets/messages that failed to decode
        self.last_error = ''

    # -- lifecycle --------------------------------------------------------------------------
    def start(self):
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._run, name='%s %s:%d' % (self.name, self.host, self.port), daemon=True
        )
        self._thread.start()

    def stop(self, join_timeout=2.0):
        self._stop.set()
        self._close('client stopped')
        if self._thread is not None:
            self._thread.join(join_timeout)
            self._thread = None

    @property
    def connected(self):
        return self._sock is not None

    # -- sending ----------------------------------------------------------------------------
    def send(self, data):
        """Send bytes on the current connection. Returns False (never raises) when not connected
        or when the send fails; a failed send closes the connection so the reader reconnects."""
        with self._sock_lock:
            sock = self._sock
            if sock is None:
                return False
            try:
                sock.sendall(data)
                return True
            except OSError as e:
                err = '%s %s:%d: send failed: %s' % (self.name, self.host, self.port, e)
        self._report(err)
        self._close(err)
        return False

    # -- internals --------------------------------------------------------------------------
    def _report(self, text):
        self.last_error = text
        try:
            self._on_error(text)
        except Exception:  # a logging callback must not kill the reader
            pass

    def _close(self, reason):
        with self._sock_lock:
            sock, self._sock = self._sock, None
        if sock is not None:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()
            try:
                self._on_connection(False, reason)
            except Exception:
                pass

    def _connect(self):
        sock = socket.create_connection((self.host, self.port), timeout=self.connect_timeout)
        _tune_socket(sock)
        sock.settimeout(self.data_timeout)
        return sock

    def _new_decoder(self):
        raise NotImplementedError

    def _handle(self, item, t_recv):
        raise NotImplementedError

    def _run(self):
        while not self._stop.is_set():
            try:
                sock = self._connect()
            except OSError as e:
                delay = self._backoff.next()
                self._report(
                    '%s %s:%d unreachable (%s); retrying in %.1f s' % (self.name, self.host, self.port, e, delay)
                )
                self._stop.wait(delay)
                continue
            with self._sock_lock:
                if self._stop.is_set():
                    sock.close()
                    break
                self._sock = sock
            self.connects += 1
            try:
                self._on_connection(True, 'connected to %s:%d' % (self.host, self.port))
            except Exception:
                pass
            reason = self._read_loop(sock)
            if not self._stop.is_set():
                self._report(reason)
            self._close(reason)
            if not self._stop.is_set():
                self._stop.wait(self._backoff.next())

    def _read_loop(self, sock):
        decoder = self._new_decoder()
        got_first = False
        while not self._stop.is_set():
            try:
                data = sock.recv(65536)
            except socket.timeout:
                return '%s %s:%d: no data for %.2f s; reconnecting' % (
                    self.name,
                    self.host,
                    self.port,
                    self.data_timeout,
                )
            except OSError as e:
                return '%s %s:%d: read failed: %s' % (self.name, self.host, self.port, e)
            if not data:
                return '%s %s:%d: connection closed by the controller' % (self.name, self.host, self.port)
            t_recv = time.monotonic()
            dropped_before = decoder.dropped
            try:
                items = decoder.feed(data)
            except up.FramingError as e:
                return '%s %s:%d: %s; reconnecting' % (self.name, self.host, self.port, e)
            if decoder.dropped != dropped_before:
                self.dropped += decoder.dropped - dropped_before
                self._report('%s %s:%d: dropped a packet: %s' % (self.name, self.host, self.port, decoder.last_error))
            for item in items:
                if not got_first:
                    got_first = True
                    self._backoff.reset()  # only a connection that delivers data counts
                try:
                    self._handle(item, t_recv)
                except Exception as e:
                    self._report('%s: packet callback failed: %r' % (self.name, e))
        return 'stopped'


class RealtimeClient(_StreamClient):
    """Realtime interface client (port 30003).

    on_packet(packet: dict, t_recv: float) is called for every decoded packet (time.monotonic()
    of the read that completed it). send_script(text) writes URScript; returns False when there
    is no connection. `last_packet` / `last_packet_time` hold the newest packet and its receive
    time; `packets` counts them, `dropped` counts rejected well-framed packets.
    """

    name = 'UR realtime'

    def __init__(self, host, port=30003, on_packet=None, **kw):
        super().__init__(host, port, **kw)
        self._on_packet = on_packet or (lambda packet, t: None)
        self.last_packet = None
        self.last_packet_time = None
        self.packets = 0

    def _new_decoder(self):
        return up.RealtimeStreamDecoder()

    def _handle(self, packet, t_recv):
        self.packets += 1
        self.last_packet, self.last_packet_time = packet, t_recv
        self._on_packet(packet, t_recv)

    def send_script(self, text):
        if not text.endswith('\n'):
            text += '\n'
        return self.send(text.encode('latin-1'))


class SecondaryClient(_StreamClient):
    """Secondary (30002) or primary (30001) interface reader: on_message(msg: dict, t_recv) for
    every decoded message; `robot_mode_data` / `version` keep the newest of each."""

    name = 'UR secondary'

    def __init__(self, host, port=30002, on_message=None, data_timeout=1.0, **kw):
        super().__init__(host, port, data_timeout=data_timeout, **kw)
        self._on_message = on_message or (lambda msg, t: None)
        self.robot_mode_data = None
        self.version = None
        self.messages = 0

    def _new_decoder(self):
        return up.PrimaryStreamDecoder()

    def _handle(self, msg, t_recv):
        self.messages += 1
        if msg['type'] == up.MSG_ROBOT_STATE and 'robot_mode_data' in msg:
            self.robot_mode_data = msg['robot_mode_data']
        elif msg['type'] == up.MSG_ROBOT_MESSAGE and msg.get('robot_message_type') == up.ROBOT_MESSAGE_VERSION:
            self.version = msg
        self._on_message(msg, t_recv)

    def send_script(self, text):
        if not text.endswith('\n'):
            text += '\n'
        return self.send(text.encode('latin-1'))


def read_controller_version(host, port=30001, timeout=1.0):
    """Connect to the primary interface, return the first version message as a dict (keys
    major, minor, bugfix, build, ...). Raises OSError / ValueError with a clear text."""
    deadline = time.monotonic() + timeout
    with socket.create_connection((host, port), timeout=timeout) as sock:
        decoder = up.PrimaryStreamDecoder()
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError('no version message from %s:%d within %.1f s' % (host, port, timeout))
            sock.settimeout(left)
            data = sock.recv(4096)
            if not data:
                raise ConnectionError('%s:%d closed before sending a version message' % (host, port))
            for msg in decoder.feed(data):
                if msg['type'] == up.MSG_ROBOT_MESSAGE and msg.get('robot_message_type') == up.ROBOT_MESSAGE_VERSION:
                    return msg


__all__ = ['Backoff', 'RealtimeClient', 'SecondaryClient', 'read_controller_version']
