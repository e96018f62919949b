"""Teleop status aggregation for operator consoles and Unity clients (no ROS import).

Folds the inputs teleop_status_node receives into the fields of hand_teleop_msgs/TeleopStatus:
  * the arm nodes' ~status (hand_teleop_msgs/ArmStatus: law, hand_present, clutch_engaged,
    input_age s, events [name, count in that status period], latency_n, latency_p50/p99_ms, software_stop),
  * the grasping node's ~status (hand_teleop_msgs/GraspStatus: events),
  * /SModelRobotInput fields (gACT, gIMC, gSTA, gDTA/B/C, gPOA/B/C),
  * /joint_states speeds (rad/s; from the velocity field, else from position differences),
  * /system_mode.
The status messages are read by their fields (any object with them will do). All times are seconds
of one caller clock (monotonic in the node). Bad input (a message without the fields, non-finite
numbers) is counted in `bad_inputs` and otherwise ignored.

Event totals count episodes, not control cycles: an event category counts once when it appears in
a node's status period after a period without it (the arm nodes report per-cycle counts, so a
0.5 s limit episode is one event, not 60).
"""

import math
from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Sequence

from hand_teleop_common.params import Param
from hand_teleop_common.vocabulary import ARM_MODES, LIMIT_EVENTS, SINGULARITY_EVENTS, STALE_EVENTS

# The ArmStatus fields the aggregator reads.
ARM_FIELDS = (
    'law',
    'software_stop',
    'hand_present',
    'clutch_engaged',
    'input_age',
    'events',
    'latency_n',
    'latency_p50_ms',
    'latency_p99_ms',
)


def param_specs():
    """Parameters of teleop_status_node."""
    return [
        Param(
            'status_rate',
            float,
            10.0,
            'Hz',
            'rate of /teleop/status (it is also sent at once when the '
            'mode, the software stop or object_detected changes)',
            min=10.0,
            max=100.0,
        ),
        Param(
            'rest_speed',
            float,
            0.01,
            'rad/s',
            'the arm is at rest when every |joint speed| in /joint_states is below this',
            min=1e-4,
            max=1.0,
        ),
        Param('rest_time', float, 0.1, 's', '... for at least this long', min=0.0, max=5.0),
        Param(
            'joint_state_timeout',
            float,
            0.5,
            's',
            '/joint_states older than this: arm_at_rest false',
            min=0.01,
            max=10.0,
        ),
        Param(
            'node_timeout', float, 1.0, 's', 'a node status older than this is ignored (node gone)', min=0.1, max=10.0
        ),
        Param(
            'recent_window',
            float,
            0.5,
            's',
            'recent_events holds the event names of the node statuses received in this window',
            min=0.05,
            max=10.0,
        ),
    ]


@dataclass(frozen=True)
class StatusConfig:
    rest_speed: float = 0.01  # rad/s
    rest_time: float = 0.1  # s
    joint_state_timeout: float = 0.5  # s
    node_timeout: float = 1.0  # s
    recent_window: float = 0.5  # s

    @classmethod
    def from_ns(cls, ns):
        return cls(
            rest_speed=ns.rest_speed,
            rest_time=ns.rest_time,
            joint_state_timeout=ns.joint_state_timeout,
            node_timeout=ns.node_timeout,
            recent_window=ns.recent_window,
        )


def next_publication(next_pub: float, period: float, now: float) -> float:
    """The next periodic publication time after one at `now` (s): unchanged when `now` is before it (an
    at-once publication keeps the periodic schedule), else one period on (from now if it fell behind)."""
    if now < next_pub:
        return next_pub
    return next_pub + period if next_pub + period > now else now + period


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def object_detected(g: Dict[str, int]) -> bool:
    """Contact on the 3F: activated and a finger stopped by contact (gDTx 1 opening / 2 closing) or
    the fingers stopped before the request (gSTA 1: one or two, 2: all)."""
    if not gripper_activated(g):
        return False
    return any(g.get(k) in (1, 2) for k in ('gDTA', 'gDTB', 'gDTC')) or g.get('gSTA') in (1, 2)


def gripper_activated(g: Dict[str, int]) -> bool:
    """gACT 1 (activation requested) and gIMC 3 (activation and mode change complete)."""
    return g.get('gACT') == 1 and g.get('gIMC') == 3


def event_dict(events: Iterable) -> Dict[str, int]:
    """EventCount[] (name, count) -> {name: count}."""
    return {e.name: e.count for e in events}


class _NodeStatus:
    def __init__(self):
        self.data = None  # the newest status message
        self.t: Optional[float] = None
        self.prev_events = frozenset()


class TeleopStatusAggregator:
    """Current TeleopStatus fields from the latest inputs. Each on_* method returns True when the
    change should be published at once (mode, software stop, object detected)."""

    def __init__(self, cfg: StatusConfig = StatusConfig()):
        self.cfg = cfg
        self.mode = ''
        self.bad_inputs = 0
        self._arm: Dict[str, _NodeStatus] = {}
        self._grasp = _NodeStatus()
        self._recent = []  # (t, frozenset of event names)
        self.limit_events = 0
        self.singularity_events = 0
        self.stale_events = 0
        self._gripper: Optional[Dict[str, int]] = None
        self.object_detected = False
        self.grasp_contacts = 0
        self._latency = (-1.0, -1.0)
        self._js_t: Optional[float] = None
        self._js_prev = None  # (t, positions) for speeds from position differences
        self._still_since: Optional[float] = None  # every sample since then below rest_speed

    # -- inputs ----------------------------------------------------------------------------------
    def on_mode(self, mode: str, t: float) -> bool:
        if not isinstance(mode, str):
            self.bad_inputs += 1
            return False
        changed = mode != self.mode
        self.mode = mode
        return changed

    def _event_names(self, msg):
        """The names of the events msg counts, or None (counted as bad) for a msg without them."""
        try:
            ev = event_dict(msg.events)
        except (AttributeError, TypeError):
            ev = None
        if ev is None:
            self.bad_inputs += 1
            return None
        return frozenset(k for k, n in ev.items() if isinstance(k, str) and _finite(n) and n > 0)

    def _note_events(self, node: _NodeStatus, names, t):
        onsets = names - node.prev_events
        node.prev_events = names
        self.limit_events += len(onsets & LIMIT_EVENTS)
        self.singularity_events += len(onsets & SINGULARITY_EVENTS)
        self.stale_events += len(onsets & STALE_EVENTS)
        if names:
            self._recent.append((t, names))

    def on_arm_status(self, node: str, msg, t: float) -> bool:
        """One ~status (ArmStatus) of reaching_node / manipulating_node (`node` = its name)."""
        if not all(hasattr(msg, f) for f in ARM_FIELDS):
            self.bad_inputs += 1
            return False
        names = self._event_names(msg)
        if names is None:
            return False
        before = self.software_stop(t)
        st = self._arm.setdefault(node, _NodeStatus())
        st.data, st.t = msg, t
        self._note_events(st, names, t)
        if msg.latency_n > 0 and _finite(msg.latency_p50_ms) and _finite(msg.latency_p99_ms):
            self._latency = (float(msg.latency_p50_ms), float(msg.latency_p99_ms))
        return self.software_stop(t) != before

    def on_grasp_status(self, msg, t: float) -> bool:
        """One ~status (GraspStatus) of grasping_node."""
        names = self._event_names(msg)
        if names is None:
            return False
        self._grasp.data, self._grasp.t = msg, t
        self._note_events(self._grasp, names, t)
        return False

    def on_gripper_input(self, fields: Dict[str, int], t: float) -> bool:
        """/SModelRobotInput as a dict of its fields."""
        g = {k: int(v) for k, v in fields.items() if isinstance(v, int) and not isinstance(v, bool)}
        self._gripper = g
        det = object_detected(g)
        rising = det and not self.object_detected
        changed = det != self.object_detected
        self.object_detected = det
        if rising:
            self.grasp_contacts += 1
        return changed

    def on_joint_state(self, positions: Sequence[float], velocities: Sequence[float], t: float) -> None:
        """/joint_states: speeds from `velocities` if given for every joint, else position differences."""
        pos = list(positions)
        if not pos or not all(_finite(v) for v in pos):
            self.bad_inputs += 1
            return
        vel = list(velocities)
        if len(vel) == len(pos) and all(_finite(v) for v in vel):
            speed = max(abs(v) for v in vel)
        elif self._js_prev is not None and len(self._js_prev[1]) == len(pos) and t > self._js_prev[0]:
            dt = t - self._js_prev[0]
            speed = max(abs(a - b) for a, b in zip(pos, self._js_prev[1])) / dt
        else:
            speed = math.inf  # unknown yet: not at rest
        self._js_prev = (t, pos)
        if self._js_t is not None and t - self._js_t > self.cfg.joint_state_timeout:
            self._still_since = None  # the stream restarts: rest must be seen for rest_time again
        self._js_t = t
        if speed >= self.cfg.rest_speed:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = t

    # -- derived fields ---------------------------------------------------------------------------
    def _fresh_arm(self, t):
        return {n: s.data for n, s in self._arm.items() if s.t is not None and t - s.t <= self.cfg.node_timeout}

    def software_stop(self, t: float) -> bool:
        return any(d.software_stop is True for d in self._fresh_arm(t).values())

    def arm_at_rest(self, t: float) -> bool:
        if self._js_t is None or t - self._js_t > self.cfg.joint_state_timeout or self._still_since is None:
            return False
        return self._js_t - self._still_since >= self.cfg.rest_time

    def snapshot(self, t: float) -> dict:
        """The TeleopStatus fields (without the header) at time t."""
        arms = self._fresh_arm(t)
        stop = self.software_stop(t)
        present = any(d.hand_present is True for d in arms.values())
        clutch = False
        if not stop and self.mode in ARM_MODES:
            for d in arms.values():
                if d.law == self.mode and d.clutch_engaged is True:
                    clutch = True
        ages = []
        for n, d in arms.items():
            a = d.input_age
            if _finite(a) and a >= 0.0:
                ages.append(float(a) + (t - self._arm[n].t))
        self._recent = [(tr, names) for tr, names in self._recent if t - tr <= self.cfg.recent_window]
        recent = sorted(set().union(*[names for _, names in self._recent])) if self._recent else []
        g = self._gripper or {}
        return dict(
            mode=self.mode,
            software_stop=stop,
            arm_at_rest=self.arm_at_rest(t),
            hand_present=present,
            clutch_engaged=clutch,
            input_age=min(ages) if ages else -1.0,
            recent_events=recent,
            limit_events=self.limit_events,
            singularity_events=self.singularity_events,
            stale_events=self.stale_events,
            gripper_activated=gripper_activated(g),
            gripper_position=[min(255, max(0, g.get(k, 0))) for k in ('gPOA', 'gPOB', 'gPOC')],
            object_detected=self.object_detected,
            grasp_contacts=self.grasp_contacts,
            latency_p50_ms=self._latency[0],
            latency_p99_ms=self._latency[1],
        )


__all__ = [
    'param_specs',
    'StatusConfig',
    'TeleopStatusAggregator',
    'object_detected',
    'gripper_activated',
    'event_dict',
    'next_publication',
    'LIMIT_EVENTS',
    'SINGULARITY_EVENTS',
    'STALE_EVENTS',
]
