"""Single-threaded socket I/O for the simulator's servers (stdlib selectors, no ROS).

`IoHub` owns a selector; servers register listening and client sockets with a callback. The
real-time loop calls `poll(timeout)` while it waits for the next physics tick, so commands are
read as soon as they arrive and no I/O thread competes with physics for the GIL.
`Connection` buffers outgoing bytes for a non-blocking client: each message is handed to one
`send()` call; a client that stops reading is dropped once its backlog passes `max_backlog`.
"""

import selectors
import socket


class IoHub:
    def __init__(self, on_error=None):
        # select() has microsecond timeout resolution (epoll/poll round up to milliseconds).
        self.sel = selectors.SelectSelector()
        self.on_error = on_error or (lambda sock, exc: None)
        self.errors = 0

    def register(self, sock, callback, events=selectors.EVENT_READ):
        self.sel.register(sock, events, callback)

    def modify(self, sock, callback, events):
        self.sel.modify(sock, events, callback)

    def unregister(self, sock):
        try:
            self.sel.unregister(sock)
        except (KeyError, ValueError):
            pass

    def poll(self, timeout):
        """Wait up to timeout seconds for socket events and dispatch them."""
        if not self.sel.get_map():
            return
        for key, mask in self.sel.select(max(0.0, timeout)):
            try:
                key.data(key.fileobj, mask)
            except Exception as exc:  # a bad client must never take the simulator down
                self.errors += 1
                self.on_error(key.fileobj, exc)
                if not isinstance(key.fileobj, socket.socket) or key.fileobj.fileno() < 0:
                    continue
                if key.fileobj.type == socket.SOCK_STREAM and _is_client(key.fileobj):
                    self.unregister(key.fileobj)
                    try:
                        key.fileobj.close()
                    except OSError:
                        pass

    def close(self):
        for key in list(self.sel.get_map().values()):
            try:
                key.fileobj.close()
            except OSError:
                pass
        self.sel.close()


def _is_client(sock):
    try:
        sock.getpeername()
        return True
    except OSError:
        return False


def listen(host, port, backlog=8):
    """Non-blocking listening TCP socket with SO_REUSEADDR."""
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind((host, port))
    s.listen(backlog)
    s.setblocking(False)
    return s


class Connection:
    """A non-blocking client socket with an output backlog."""

    def __init__(self, hub, sock, on_readable, on_closed, max_backlog=262144):
        self.hub = hub
        self.sock = sock
        self.peer = sock.getpeername()
        self.out = bytearray()
        self.max_backlog = max_backlog
        self.closed = False
        self._on_readable = on_readable
        self._on_closed = on_closed
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        hub.register(sock, self._event)

    def _event(self, sock, mask):
        if mask & selectors.EVENT_WRITE:
            self._flush()
        if mask & selectors.EVENT_READ and not self.closed:
            try:
                data = sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                data = b''
            if not data:
                self.close()
                return
            self._on_readable(self, data)

    def send(self, data):
        """Queue one message; sent with a single send() when the socket is writable."""
        if self.closed:
            return
        if self.out:
            self.out += data
            if len(self.out) > self.max_backlog:
                self.close()
            return
        try:
            n = self.sock.send(data)
        except (BlockingIOError, InterruptedError):
            n = 0
        except OSError:
            self.close()
            return
        if n < len(data):
            self.out += data[n:]
            self.hub.modify(self.sock, self._event, selectors.EVENT_READ | selectors.EVENT_WRITE)

    def _flush(self):
        try:
            n = self.sock.send(self.out)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            self.close()
            return
        del self.out[:n]
        if not self.out:
            self.hub.modify(self.sock, self._event, selectors.EVENT_READ)

    def close(self):
        if self.closed:
            return
        self.closed = True
        self.hub.unregister(self.sock)
        try:
            self.sock.close()
        except OSError:
            pass
        self._on_closed(self)


__all__ = ['IoHub', 'Connection', 'listen']
