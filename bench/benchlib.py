"""Shared helpers for the bench/ scripts: a VM-stall detector, a private roscore, percentiles and
table printing.

These 2-core VMs freeze both CPUs for 10–140 ms every 1–2 s, so raw p99/max mostly measure the VM.
`StallDetector` runs a side thread that sleeps 1 ms at a time and records every wake-up gap longer
than `threshold`; `excluding_stalls()` drops samples whose time window overlaps one of those gaps,
which gives the stall-excluded p99 the benches report next to the raw numbers.
"""
import contextlib
import os
import socket
import subprocess
import threading
import time

import numpy as np


class StallDetector:
    def __init__(self, threshold=0.005, tick=0.001):
        self.threshold = threshold
        self.tick = tick
        self.stalls = []  # (start, end) monotonic seconds
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        last = time.monotonic()
        while not self._stop.is_set():
            time.sleep(self.tick)
            now = time.monotonic()
            if now - last > self.threshold + self.tick:
                self.stalls.append((last, now))
            last = now

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()

    def overlaps(self, start, end, margin=0.001):
        return any(s - margin < end and start < e + margin for s, e in self.stalls)

    def excluding_stalls(self, windows, values):
        """values[i] measured over windows[i] = (start, end); keep those not touching a stall."""
        return np.array([v for (s, e), v in zip(windows, values) if not self.overlaps(s, e)])

    def summary(self):
        d = np.array([e - s for s, e in self.stalls]) if self.stalls else np.zeros(0)
        return {'count': len(d), 'max_ms': float(d.max() * 1e3) if len(d) else 0.0,
                'total_ms': float(d.sum() * 1e3)}


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def private_roscore():
    """Start a roscore on a free port; sets ROS_MASTER_URI in os.environ for children and rospy."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f'http://127.0.0.1:{port}')
    proc = subprocess.Popen(['roscore', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    os.environ['ROS_MASTER_URI'] = env['ROS_MASTER_URI']
    try:
        import rosgraph
        deadline = time.monotonic() + 20
        while not rosgraph.is_master_online(env['ROS_MASTER_URI']):
            if time.monotonic() > deadline:
                raise RuntimeError('roscore did not come up')
            time.sleep(0.1)
        yield env
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def pct(values, q):
    values = np.asarray(values, dtype=float)
    return float(np.percentile(values, q)) if len(values) else float('nan')


def print_table(title, header, rows):
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(header)]
    print(f'\n{title}')
    print('  '.join(str(h).rjust(w) for h, w in zip(header, widths)))
    print('  '.join('-' * w for w in widths))
    for r in rows:
        print('  '.join(str(c).rjust(w) for c, w in zip(r, widths)))
