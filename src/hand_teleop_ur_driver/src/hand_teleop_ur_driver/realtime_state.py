"""What ur_driver_node publishes from the realtime packets (no ROS): each packet once, only finite
ones, stamps that never go backwards, and the robot/safety mode names only when they change."""

import math

from hand_teleop_ur_driver import ur_protocol as up

NEW, REPEATED, NOT_FINITE = 'new', 'repeated', 'not finite'
_FINITE_FIELDS = ('q_actual', 'qd_actual', 'i_actual', 'tool_vector_actual')
STAMP_STEP_NS = 1000  # a stamp that would not increase is moved this far past the previous one


class PacketGate:
    """Classifies realtime packets: a repeated controller time is not new state, and a packet with
    NaN/inf joint or mode values is dropped (the next finite one with a new time passes)."""

    def __init__(self):
        self.last_time = None

    def reset(self):
        """After a connection loss: the next packet is new whatever its time."""
        self.last_time = None

    def classify(self, pkt):
        if pkt['time'] == self.last_time:
            return REPEATED
        if not all(math.isfinite(v) for k in _FINITE_FIELDS for v in pkt[k]) or not math.isfinite(
            pkt['robot_mode'] + pkt['safety_mode']
        ):
            return NOT_FINITE
        self.last_time = pkt['time']
        return NEW


class StrictlyIncreasingStamp:
    """Stamp = time of the socket read that completed the packet, kept strictly increasing (two
    packets from one read, or clock sampling noise, must not go backwards)."""

    def __init__(self):
        self.last_ns = None

    def next(self, now_ns, age_s):
        stamp = now_ns - int(round(max(0.0, age_s) * 1e9))
        if self.last_ns is not None and stamp <= self.last_ns:
            stamp = self.last_ns + STAMP_STEP_NS
        self.last_ns = stamp
        return stamp


def mode_names(pkt):
    """(robot mode, safety mode) names of a realtime packet; unknown codes as MODE_<n> / SAFETY_<n>."""
    return (
        up.ROBOT_MODE_NAMES.get(int(pkt['robot_mode']), 'MODE_%g' % pkt['robot_mode']),
        up.SAFETY_MODE_NAMES.get(int(pkt['safety_mode']), 'SAFETY_%g' % pkt['safety_mode']),
    )


class ModeLatch:
    """Reports a robot or safety mode only when it differs from the last one reported."""

    def __init__(self):
        self.mode = self.safety = None

    def update(self, mode, safety):
        """(new robot mode or None, new safety mode or None)."""
        new_mode = mode if mode != self.mode else None
        new_safety = safety if safety != self.safety else None
        self.mode, self.safety = mode, safety
        return new_mode, new_safety


__all__ = ['NEW', 'REPEATED', 'NOT_FINITE', 'PacketGate', 'StrictlyIncreasingStamp', 'mode_names', 'ModeLatch']
