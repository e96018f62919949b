"""UR CB3 controller TCP interfaces served from the simulated cell (stdlib sockets, no ROS).

Ports (defaults of the real controller): 30001 primary (version message on connect, then robot
state at 10 Hz), 30002 secondary (robot state at 10 Hz), 30003 realtime (1060-byte software-3.4
packets at 125 Hz). Every port also accepts URScript: the byte stream is split into programs
(ScriptFramer) and each program replaces the running one (ScriptExecutor); rejected programs are
counted and reported through `on_log`, nothing moves. Packets are built with the shared codec
hand_teleop_ur_driver.ur_protocol and sent with one send() each, TCP_NODELAY, on the controller
clock (a realtime packet every 0.008 s of simulated time, a state message every 0.1 s).
"""

from hand_teleop_ur_driver import ur_protocol
from ur5_sim.io_hub import Connection, listen
from ur5_sim.urscript import ScriptFramer

STATE_PERIOD = 0.1  # s, primary/secondary state stream period (10 Hz)


class URControllerServer:
    """Serves the three UR ports for a SimCell. Call `on_tick()` after every cell.step()."""

    def __init__(
        self, cell, hub, host='0.0.0.0', primary_port=30001, secondary_port=30002, realtime_port=30003, on_log=None
    ):
        self.cell = cell
        self.hub = hub
        self.on_log = on_log or (lambda level, msg: None)
        self.clients = {'primary': [], 'secondary': [], 'realtime': []}
        self.listeners = {}
        self._state_every = int(round(STATE_PERIOD / cell.dt))
        self.rt_packets_sent = 0
        self.state_messages_sent = 0
        for kind, port in (('primary', primary_port), ('secondary', secondary_port), ('realtime', realtime_port)):
            sock = listen(host, port)
            self.listeners[kind] = sock
            hub.register(sock, lambda s, m, kind=kind: self._accept(s, kind))

    @property
    def ports(self):
        return {k: s.getsockname()[1] for k, s in self.listeners.items()}

    def _accept(self, lsock, kind):
        try:
            sock, _ = lsock.accept()
        except (BlockingIOError, InterruptedError, OSError):
            return
        framer = ScriptFramer()
        conn = Connection(
            self.hub, sock, lambda c, data: self._received(c, framer, data), lambda c: self._closed(c, kind)
        )
        self.clients[kind].append(conn)
        self.on_log('info', 'UR %s client connected from %s:%d' % ((kind,) + tuple(conn.peer[:2])))
        if kind == 'primary':
            major, minor, bugfix, build = ur_protocol.SOFTWARE_VERSION
            conn.send(ur_protocol.pack_version_message(major, minor, bugfix, build, ur_protocol.SOFTWARE_BUILD_DATE))
        if kind in ('primary', 'secondary'):
            conn.send(self._state_message())

    def _closed(self, conn, kind):
        if conn in self.clients[kind]:
            self.clients[kind].remove(conn)
        self.on_log('info', 'UR %s client %s:%d disconnected' % ((kind,) + tuple(conn.peer[:2])))

    def _received(self, conn, framer, data):
        for what, item in framer.feed(data):
            if what == 'error':
                self.on_log('warn', 'URScript from %s:%d rejected: %s' % (conn.peer[0], conn.peer[1], item))
                continue
            err = self.cell.script.submit(item)
            if err:
                self.on_log(
                    'warn',
                    'URScript from %s:%d rejected (compile error): %s; script: %r'
                    % (conn.peer[0], conn.peer[1], err, item[:200]),
                )

    def _state_message(self):
        return ur_protocol.pack_state_message(*self.cell.state_message_parts())

    def on_tick(self):
        """Send what is due at the current controller tick."""
        cell = self.cell
        if self.clients['realtime'] and cell.rt_packet_due:
            packet = ur_protocol.pack_realtime(cell.realtime_values())
            for conn in list(self.clients['realtime']):
                conn.send(packet)
            self.rt_packets_sent += 1
        if (self.clients['primary'] or self.clients['secondary']) and cell.ticks % self._state_every == 0:
            msg = self._state_message()
            for conn in list(self.clients['primary']) + list(self.clients['secondary']):
                conn.send(msg)
            self.state_messages_sent += 1

    def close(self):
        for kind in self.clients:
            for conn in list(self.clients[kind]):
                conn.close()
        for sock in self.listeners.values():
            self.hub.unregister(sock)
            sock.close()


__all__ = ['URControllerServer', 'STATE_PERIOD']
