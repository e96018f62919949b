"""Tiny loopback TCP server for client tests: each accepted connection runs handler(conn, index)
in its own thread; bytes the client sends are collected by `recv_into_log`."""

import socket
import threading
import time


class LoopbackServer:
    def __init__(self, handler):
        self.handler = handler
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(('127.0.0.1', 0))
        self.sock.listen(8)
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.connections = 0
        self.received = bytearray()
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._conns = []
        self._thread = threading.Thread(target=self._accept, daemon=True)
        self._thread.start()

    def _accept(self):
        while not self._stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            idx = self.connections
            self.connections += 1
            self._conns.append(conn)
            threading.Thread(target=self._run, args=(conn, idx), daemon=True).start()

    def _run(self, conn, idx):
        try:
            self.handler(self, conn, idx)
        except OSError:
            pass

    def recv_into_log(self, conn, duration):
        """Read what the client sends for `duration` s."""
        end = time.monotonic() + duration
        conn.settimeout(0.02)
        while time.monotonic() < end and not self._stop.is_set():
            try:
                data = conn.recv(4096)
            except socket.timeout:
                continue
            if not data:
                return
            with self.lock:
                self.received += data

    def close(self):
        self._stop.set()
        self.sock.close()
        for c in self._conns:
            try:
                c.close()
            except OSError:
                pass
        self._thread.join(1.0)


def wait_for(pred, timeout=3.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.005)
    return pred()
