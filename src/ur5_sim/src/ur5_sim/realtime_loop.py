"""Wall-clock real-time stepping (pure, no ROS): calls `tick()` every `dt` seconds of wall time
and `idle(timeout)` (socket polling) in between, and reports its real-time factor.

Each tick knows the wall time it stands for (`scheduled`, its deadline): catch-up ticks after a
stall run late, but their state belongs to their scheduled time, so ground truth is stamped with it.
Deadlines accumulate (next += dt) so the average rate is exact even when a wake-up is late; if the
loop falls more than `max_lag` behind (machine overloaded, process stopped) it drops the backlog
instead of running a burst of catch-up ticks, and the real-time factor shows the loss.
"""

import time


class RealTimeLoop:
    def __init__(self, dt, tick, idle, max_lag=0.25, clock=time.perf_counter):
        self.dt = float(dt)
        self.tick = tick
        self.idle = idle
        self.max_lag = float(max_lag)
        self.clock = clock
        self.ticks = 0
        self.dropped_ticks = 0
        self._win_start = None
        self._win_ticks = 0
        self.scheduled = None  # clock() time this tick stands for (its deadline), set before tick()
        self.rtf = 0.0  # sim time / wall time over the last report window
        self.busy_fraction = 0.0  # wall time spent in tick() / window

    def run(self, should_stop, report_every=1.0, on_report=None):
        """Run until should_stop() is true. on_report(loop) every report_every wall seconds."""
        now = self.clock()
        nxt = now
        self._win_start, self._win_ticks, busy = now, 0, 0.0
        while not should_stop():
            now = self.clock()
            if now >= nxt:
                t0 = now
                self.scheduled = nxt
                self.tick()
                self.ticks += 1
                self._win_ticks += 1
                nxt += self.dt
                t1 = self.clock()
                busy += t1 - t0
                if t1 - nxt > self.max_lag:
                    skipped = int((t1 - nxt) / self.dt)
                    self.dropped_ticks += skipped
                    nxt = t1
                if t1 > nxt:
                    # Behind schedule (catching up): still read sockets without waiting, so a
                    # command is never held back by a burst of catch-up ticks.
                    self.idle(0.0)
                if t1 - self._win_start >= report_every:
                    span = t1 - self._win_start
                    self.rtf = self._win_ticks * self.dt / span
                    self.busy_fraction = busy / span
                    self._win_start, self._win_ticks, busy = t1, 0, 0.0
                    if on_report:
                        on_report(self)
                continue
            self.idle(nxt - now)


__all__ = ['RealTimeLoop']
