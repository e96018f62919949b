"""Robotiq 3F gripper Modbus TCP server on the simulated gripper model (stdlib sockets, no ROS).

Like the gripper's own server (leap_and_robotiq.md §4.3): FC04 Read Input Registers returns the
8 status registers from address 0; FC16 Write Multiple Registers writes the 8 command registers
from address 0 (a partial write updates only the registers written); every reply echoes the
request's transaction and unit id (the gripper does not filter on unit id). Malformed requests
get Modbus exception responses (illegal function / data address / data value); a header that
cannot be Modbus TCP (protocol id != 0, absurd length) closes the connection because the stream
cannot be resynchronised. Codecs: hand_teleop_gripper.modbus_tcp and robotiq_registers.
"""

from hand_teleop_gripper import modbus_tcp as mb
from hand_teleop_gripper import robotiq_registers as rr
from ur5_sim.io_hub import Connection, listen

MAX_BUFFER = 4096


class GripperModbusServer:
    def __init__(self, gripper, hub, host='0.0.0.0', port=502, on_log=None):
        self.gripper = gripper
        self.hub = hub
        self.on_log = on_log or (lambda level, msg: None)
        self.command_registers = [0] * rr.REGISTER_COUNT
        self.clients = []
        self.requests = 0
        self.exceptions = 0
        self.listener = listen(host, port)
        hub.register(self.listener, self._accept)

    @property
    def port(self):
        return self.listener.getsockname()[1]

    def _accept(self, lsock, mask):
        try:
            sock, _ = lsock.accept()
        except (BlockingIOError, InterruptedError, OSError):
            return
        state = {'buf': b''}
        conn = Connection(self.hub, sock, lambda c, d: self._received(c, state, d), self._closed)
        self.clients.append(conn)
        self.on_log('info', 'Modbus client connected from %s:%d' % tuple(conn.peer[:2]))

    def _closed(self, conn):
        if conn in self.clients:
            self.clients.remove(conn)

    def _received(self, conn, state, data):
        state['buf'] += data
        while not conn.closed:
            try:
                frame, rest = mb.parse_frame(state['buf'])
            except mb.ModbusError as e:
                self.on_log(
                    'warn', 'Modbus stream from %s:%d is not Modbus TCP (%s); closing' % (conn.peer[0], conn.peer[1], e)
                )
                conn.close()
                return
            if frame is None:
                if len(state['buf']) > MAX_BUFFER:
                    conn.close()
                return
            state['buf'] = rest
            conn.send(self.handle(frame))

    def handle(self, frame):
        """Reply bytes for one request frame."""
        self.requests += 1
        fc = frame.pdu[0]
        try:
            if fc == mb.FC_READ_INPUT_REGISTERS:
                address, count = mb.parse_read_input_registers_request(frame.pdu)
                if address + count > rr.REGISTER_COUNT:
                    raise mb.ModbusError(
                        'read of %d registers at %d beyond the %d status registers'
                        % (count, address, rr.REGISTER_COUNT),
                        mb.ILLEGAL_DATA_ADDRESS,
                    )
                regs = rr.status_to_registers(self.gripper.status())
                return mb.build_read_input_registers_response(
                    frame.transaction_id, frame.unit_id, regs[address : address + count]
                )
            if fc == mb.FC_WRITE_MULTIPLE_REGISTERS:
                address, regs = mb.parse_write_multiple_registers_request(frame.pdu)
                if address + len(regs) > rr.REGISTER_COUNT:
                    raise mb.ModbusError(
                        'write of %d registers at %d beyond the %d command registers'
                        % (len(regs), address, rr.REGISTER_COUNT),
                        mb.ILLEGAL_DATA_ADDRESS,
                    )
                self.command_registers[address : address + len(regs)] = regs
                self.gripper.write(rr.registers_to_command(self.command_registers))
                return mb.build_write_multiple_registers_response(
                    frame.transaction_id, frame.unit_id, address, len(regs)
                )
            raise mb.ModbusError('function 0x%02X not supported' % fc, mb.ILLEGAL_FUNCTION)
        except mb.ModbusError as e:
            self.exceptions += 1
            code = e.code if e.code is not None else mb.ILLEGAL_DATA_VALUE
            self.on_log('warn', 'Modbus request rejected: %s' % e)
            return mb.build_exception_response(frame.transaction_id, frame.unit_id, fc, code)

    def close(self):
        for conn in list(self.clients):
            conn.close()
        self.hub.unregister(self.listener)
        self.listener.close()


__all__ = ['GripperModbusServer']
