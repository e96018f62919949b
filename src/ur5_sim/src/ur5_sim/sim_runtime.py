"""The running simulator without ROS: SimCell + UR controller server + gripper Modbus server,
stepped in wall-clock real time by one thread (physics, motion control and socket I/O
interleaved, see realtime_loop / io_hub). The ROS node and the tests both use this.

Hooks: `add_periodic(period_s, fn)` runs fn(runtime) every period of *simulated* time inside the
loop (ground-truth publishing, camera state snapshots); keep them short.
"""

import threading

from ur5_sim.cell import CellConfig, SimCell
from ur5_sim.io_hub import IoHub
from ur5_sim.modbus_server import GripperModbusServer
from ur5_sim.realtime_loop import RealTimeLoop
from ur5_sim.ur_controller_server import URControllerServer


class SimRuntime:
    def __init__(
        self,
        cell_cfg=None,
        host='0.0.0.0',
        primary_port=30001,
        secondary_port=30002,
        realtime_port=30003,
        modbus_port=502,
        on_log=None,
        max_lag=0.5,
    ):
        self.on_log = on_log or (lambda level, msg: None)
        self.cell = SimCell(cell_cfg or CellConfig())
        self.hub = IoHub(
            on_error=lambda sock, exc: self.on_log(
                'error', 'socket handler failed (%s: %s); client dropped' % (type(exc).__name__, exc)
            )
        )
        try:
            self.ur = URControllerServer(
                self.cell, self.hub, host, primary_port, secondary_port, realtime_port, on_log=self.on_log
            )
            self.modbus = GripperModbusServer(self.cell.gripper, self.hub, host, modbus_port, on_log=self.on_log)
        except OSError:
            self.hub.close()
            self.cell.close()
            raise
        self.loop = RealTimeLoop(self.cell.dt, self.tick, self.hub.poll, max_lag=max_lag)
        self._periodic = []
        self._stop = threading.Event()
        self._thread = None

    def add_periodic(self, period, fn):
        every = max(1, int(round(period / self.cell.dt)))
        self._periodic.append((every, fn))

    def tick(self):
        self.cell.step()
        self.ur.on_tick()
        t = self.cell.ticks
        for every, fn in self._periodic:
            if t % every == 0:
                fn(self)

    def run(self, report_every=1.0, on_report=None):
        """Blocking: run until stop()."""
        self.loop.run(self._stop.is_set, report_every, on_report)

    def start(self, **kw):
        """Run in a background thread (tests, bench)."""
        self._thread = threading.Thread(target=self.run, kwargs=kw, name='ur5_sim', daemon=True)
        self._thread.start()
        return self

    def stop(self):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5.0)
            self._thread = None

    def close(self):
        self.stop()
        self.ur.close()
        self.modbus.close()
        self.hub.close()
        self.cell.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


__all__ = ['SimRuntime']
