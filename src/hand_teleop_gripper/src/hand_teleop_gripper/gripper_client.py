"""Modbus TCP client for the Robotiq 3-finger gripper (stdlib sockets, no ROS).

Synchronous request/response, one request in flight: every request gets the next transaction id,
and the reply must carry the same transaction id, unit id and function (a late reply to an
earlier, timed-out request is discarded). Connection errors close the socket; the next request
reconnects, but not before the back-off delay has passed (calls in between fail fast with
GripperConnectionError). Byte packing lives in modbus_tcp / robotiq_registers.
"""

import socket
import time

from hand_teleop_common.backoff import Backoff
from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rq


class GripperConnectionError(ConnectionError):
    """No usable connection (unreachable, timed out, closed, out-of-sync stream)."""


class GripperTimeout(GripperConnectionError):
    """No reply within the timeout. The connection is kept (a late reply is skipped by its
    transaction id) until `max_timeouts` requests in a row time out."""


class ModbusTcpClient:
    def __init__(
        self,
        host,
        port=502,
        unit_id=rq.DEFAULT_UNIT_ID,
        timeout=0.2,
        connect_timeout=1.0,
        reconnect_min=0.1,
        reconnect_max=2.0,
        max_timeouts=3,
    ):
        if timeout <= 0 or connect_timeout <= 0:
            raise ValueError('timeout and connect_timeout must be > 0')
        if not 0 <= unit_id <= 255:
            raise ValueError('unit_id must be 0..255, got %r' % unit_id)
        self.host, self.port, self.unit_id = host, int(port), unit_id
        self.timeout, self.connect_timeout = timeout, connect_timeout
        self._backoff = Backoff(reconnect_min, reconnect_max)
        self._next_attempt = 0.0
        self._sock = None
        self._buf = b''
        self._tid = 0
        self.connects = 0
        self.stale_replies = 0  # replies with an old transaction id that were skipped
        self.max_timeouts = max(1, int(max_timeouts))
        self._timeouts_in_row = 0
        self.last_error = ''

    @property
    def connected(self):
        return self._sock is not None

    def close(self):
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None
                self._buf = b''

    def _fail(self, text):
        self.close()
        self._next_attempt = time.monotonic() + self._backoff.next()
        self.last_error = text
        raise GripperConnectionError('gripper %s:%d: %s' % (self.host, self.port, text))

    def _timed_out(self):
        self._timeouts_in_row += 1
        text = 'no reply within %.3f s' % self.timeout
        if self._timeouts_in_row >= self.max_timeouts:
            self._timeouts_in_row = 0
            self._fail('%s (%d requests in a row); reconnecting' % (text, self.max_timeouts))
        self.last_error = text
        raise GripperTimeout('gripper %s:%d: %s' % (self.host, self.port, text))

    def _ensure_connected(self):
        if self._sock is not None:
            return
        wait = self._next_attempt - time.monotonic()
        if wait > 0:
            raise GripperConnectionError(
                'gripper %s:%d not connected (%s); next attempt in %.2f s'
                % (self.host, self.port, self.last_error, wait)
            )
        try:
            sock = socket.create_connection((self.host, self.port), timeout=self.connect_timeout)
        except OSError as e:
            self._fail('unreachable (%s)' % e)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock, self._buf = sock, b''
        self.connects += 1

    def _next_tid(self):
        self._tid = (self._tid + 1) & 0xFFFF
        return self._tid

    def request(self, build, function):
        """Send the frame made by build(tid, unit_id); return the matching reply's PDU."""
        self._ensure_connected()
        tid = self._next_tid()
        frame = build(tid, self.unit_id)
        deadline = time.monotonic() + self.timeout
        try:
            self._sock.sendall(frame)
        except OSError as e:
            self._fail('send failed (%s)' % e)
        while True:
            try:
                reply, self._buf = mb.parse_frame(self._buf)
            except mb.ModbusError as e:
                self._fail('garbage on the connection (%s)' % e)
            if reply is not None:
                if reply.transaction_id != tid:
                    self.stale_replies += 1
                    continue
                if reply.unit_id != self.unit_id:
                    self._fail('reply unit id %d, expected %d' % (reply.unit_id, self.unit_id))
                if reply.function & 0x7F != function:
                    self._fail('reply function 0x%02X to a 0x%02X request' % (reply.function, function))
                self._backoff.reset()
                self._timeouts_in_row = 0
                return reply.pdu
            left = deadline - time.monotonic()
            if left <= 0:
                self._timed_out()
            try:
                self._sock.settimeout(left)
                data = self._sock.recv(4096)
            except socket.timeout:
                self._timed_out()
            except OSError as e:
                self._fail('read failed (%s)' % e)
            if not data:
                self._fail('connection closed by the gripper')
            self._buf += data

    def read_input_registers(self, address, count):
        pdu = self.request(
            lambda tid, unit: mb.build_read_input_registers_request(tid, unit, address, count),
            mb.FC_READ_INPUT_REGISTERS,
        )
        return mb.parse_read_input_registers_response(pdu, expected_count=count)

    def write_multiple_registers(self, address, values):
        values = list(values)
        pdu = self.request(
            lambda tid, unit: mb.build_write_multiple_registers_request(tid, unit, address, values),
            mb.FC_WRITE_MULTIPLE_REGISTERS,
        )
        got_address, got_count = mb.parse_write_multiple_registers_response(pdu)
        if (got_address, got_count) != (address, len(values)):
            raise mb.ModbusError(
                'FC16 reply confirms %d registers at %d, wrote %d at %d'
                % (got_count, got_address, len(values), address)
            )


class RobotiqGripperClient(ModbusTcpClient):
    """Robotiq 3F registers over Modbus TCP: status dicts in, command dicts out."""

    def read_status(self):
        """SModel_robot_input fields as a dict (FC04, 8 registers from 0)."""
        return rq.registers_to_status(self.read_input_registers(rq.STATUS_REGISTER_ADDRESS, rq.REGISTER_COUNT))

    def write_command(self, command):
        """Write SModel_robot_output fields (FC16, 8 registers from 0). Out-of-range -> ValueError."""
        self.write_multiple_registers(rq.COMMAND_REGISTER_ADDRESS, rq.command_to_registers(command))


__all__ = ['GripperConnectionError', 'GripperTimeout', 'ModbusTcpClient', 'RobotiqGripperClient']
