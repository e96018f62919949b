"""Session replay timeline for the console (no ROS import): which recorded messages are due when,
under play / pause / seek / rate / stop, plus the bag listing and the command parser of
session_replay_node, and what the node does with a parsed command and reports as its state.

Messages are published as recorded (header stamps untouched, like `rosbag play` behind
play_session.py). Seeking makes the hand stream jump in time and place; the arm nodes only treat
that as a new anchor when there is also an arrival gap (control_laws: stamp steps outside
0..max_frame_interval fall back to the arrival interval; the One-Euro filters restart after a
filter_reset_after gap). So after a seek (and after a load / stop / restart) nothing is published
until `gap` s after the last published frame, with the position held; then the mode in effect at
that position in the bag is published again before the frames. Pause just stops publishing (the
arm nodes' stale-input timeout brings the arm to rest; a resumed stream continues smoothly).
"""

import bisect
import json
import math
import os
from typing import Dict, List, Optional, Sequence, Tuple

from hand_teleop_common.params import Param

OPS = ('load', 'play', 'pause', 'seek', 'rate', 'stop')
MIN_RATE, MAX_RATE = 0.1, 4.0


def param_specs():
    """Parameters of session_replay_node."""
    return [
        Param(
            'session_dirs',
            list,
            ['sessions'],
            '',
            'folders whose *.bag files the console may load (by file '
            'name; relative paths are relative to the hand_teleop_sessions package)',
            check=_check_dirs,
        ),
        Param('state_rate', float, 5.0, 'Hz', 'rate of /teleop/replay/state', min=0.5, max=50.0),
        Param(
            'seek_gap',
            float,
            0.75,
            's',
            'silence between the last published frame and the first after a '
            'seek / load / restart; must exceed the arm nodes\' filter_reset_after (0.5 s) and '
            'max_frame_interval (0.1 s) so the hand re-anchors instead of jumping',
            min=0.6,
            max=10.0,
        ),
        Param('rate', float, 1.0, '', 'initial playback rate factor', min=MIN_RATE, max=MAX_RATE),
    ]


def _check_dirs(v):
    if not v or not all(isinstance(d, str) and d for d in v):
        return 'must be a non-empty list of folder paths'
    return None


def list_bags(dirs: Sequence[str]) -> Dict[str, str]:
    """{file name: path} of the *.bag files directly in `dirs` (the first folder wins a name)."""
    out = {}
    for d in dirs:
        try:
            names = sorted(os.listdir(d))
        except OSError:
            continue
        for n in names:
            p = os.path.join(d, n)
            if n.endswith('.bag') and n not in out and os.path.isfile(p):
                out[n] = p
    return out


def _valid_id(cid) -> bool:
    return not isinstance(cid, bool) and isinstance(cid, (int, str)) and len(str(cid)) <= 64


def command_id(text):
    """The command's "id" if it is a valid one (echoed as state.last_id even when the command
    itself is refused, so a client can tell its command was handled), else None."""
    try:
        cid = json.loads(text).get('id')
    except (TypeError, ValueError, AttributeError):
        return None
    return cid if _valid_id(cid) else None


def parse_command(text) -> dict:
    """Validated replay command from its JSON text; raises ValueError saying what is wrong."""
    try:
        d = json.loads(text)
    except (TypeError, ValueError):
        raise ValueError('command is not JSON') from None
    if not isinstance(d, dict) or d.get('op') not in OPS:
        raise ValueError(f'command needs "op" one of {list(OPS)}')
    op = d['op']
    cmd = {'op': op}
    if d.get('id') is not None:
        if not _valid_id(d['id']):
            raise ValueError('"id" must be an integer or a string of up to 64 characters')
        cmd['id'] = d['id']
    if op == 'load':
        bag = d.get('bag')
        if not isinstance(bag, str) or not bag or '/' in bag or '\\' in bag or bag in ('.', '..'):
            raise ValueError('load needs "bag": a name from state.bags')
        return dict(cmd, bag=bag)
    if op == 'seek':
        t = d.get('t')
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0:
            raise ValueError('seek needs "t": s from the bag start, >= 0')
        return dict(cmd, t=float(t))
    if op == 'rate':
        r = d.get('rate')
        if (
            isinstance(r, bool)
            or not isinstance(r, (int, float))
            or not math.isfinite(r)
            or not MIN_RATE <= r <= MAX_RATE
        ):
            raise ValueError(f'rate needs "rate" in {MIN_RATE}..{MAX_RATE}')
        return dict(cmd, rate=float(r))
    return cmd


class ReplayTimeline:
    """Play position over a list of (t s from the bag start, topic, payload), by a wall clock
    (monotonic s) given to every call. `mode_topic` messages are re-published after a jump."""

    def __init__(
        self,
        messages: List[Tuple[float, str, object]],
        mode_topic: str,
        gap: float,
        rate: float = 1.0,
        last_published: Optional[float] = None,
    ):
        """last_published: wall time of the last message published from a previous timeline (the
        gap applies across bags too)."""
        self.msgs = sorted(messages, key=lambda m: m[0])
        self.times = [m[0] for m in self.msgs]
        self.duration = self.times[-1] if self.times else 0.0
        self.mode_topic = mode_topic
        self.gap = gap
        self.rate = rate
        self.playing = False
        self._pos0 = 0.0  # position at wall time _wall0 (held until then)
        self._wall0 = 0.0
        self._idx = 0  # next message to publish
        self._last_pub = last_published  # wall time of the last published message
        self._jumped = True  # a jump since the last published message: gap + mode first

    @property
    def last_published(self) -> Optional[float]:
        return self._last_pub

    def position(self, now: float) -> float:
        if not self.playing:
            return self._pos0
        return min(self.duration, self._pos0 + max(0.0, now - self._wall0) * self.rate)

    def _hold_until(self, now):
        if self._jumped and self._last_pub is not None:
            return max(now, self._last_pub + self.gap)
        return now

    def play(self, now: float):
        if self.playing:
            return
        if self._idx >= len(self.msgs):
            self._seek_to(0.0)  # at the end: play again from the start
        self.playing = True
        self._wall0 = self._hold_until(now)

    def pause(self, now: float):
        if self.playing:
            self._pos0 = self.position(now)
            self.playing = False

    def stop(self, now: float):
        self.playing = False
        self._seek_to(0.0)

    def seek(self, t: float, now: float):
        self._seek_to(min(max(0.0, t), self.duration))
        if self.playing:
            self._wall0 = self._hold_until(now)

    def set_rate(self, rate: float, now: float):
        if self.playing:
            self._pos0 = self.position(now)
            self._wall0 = max(now, self._wall0)
        self.rate = rate

    def _seek_to(self, t):
        self._pos0 = t
        self._idx = bisect.bisect_left(self.times, t)
        self._jumped = True

    def _mode_at(self, idx):
        for i in range(idx - 1, -1, -1):
            if self.msgs[i][1] == self.mode_topic:
                return self.msgs[i]
        return None

    def due(self, now: float) -> List[Tuple[float, str, object]]:
        """Messages to publish now (in order); ends playback at the end of the bag."""
        if not self.playing or now < self._wall0:
            return []
        pos = self.position(now)
        out = []
        if self._jumped:
            m = self._mode_at(self._idx)
            if m is not None and not (
                self._idx < len(self.msgs)
                and self.msgs[self._idx][1] == self.mode_topic
                and self.times[self._idx] <= pos
            ):
                out.append(m)
        end = bisect.bisect_right(self.times, pos, lo=self._idx)
        out += self.msgs[self._idx : end]
        self._idx = end
        if out:
            self._last_pub = now
            self._jumped = False
        if self._idx >= len(self.msgs) and pos >= self.duration:
            self._pos0 = self.duration
            self.playing = False
        return out

    def next_due(self, now: float) -> Optional[float]:
        """Wall time of the next message (None when not playing)."""
        if not self.playing:
            return None
        if self._idx >= len(self.msgs):
            return now
        return max(self._wall0, self._wall0 + (self.times[self._idx] - self._pos0) / self.rate)


def apply_command(timeline: Optional[ReplayTimeline], cmd: dict, rate: float, now: float) -> float:
    """Apply a parsed rate / play / pause / seek / stop command to the loaded timeline (None: no
    bag loaded); returns the playback rate in effect after it. Raises ValueError when the command
    needs a bag and none is loaded. "load" reads a bag: the node's job, refused here."""
    op = cmd['op']
    if op == 'load':
        raise ValueError('load is handled by the node')
    if op == 'rate':
        if timeline is not None:
            timeline.set_rate(cmd['rate'], now)
        return cmd['rate']
    if timeline is None:
        raise ValueError(f'{op}: no bag loaded')
    if op == 'play':
        timeline.play(now)
    elif op == 'pause':
        timeline.pause(now)
    elif op == 'seek':
        timeline.seek(cmd['t'], now)
    elif op == 'stop':
        timeline.stop(now)
    return rate


def replay_state(
    bags: Sequence[str],
    bag: Optional[str],
    timeline: Optional[ReplayTimeline],
    now: float,
    rate: float,
    error: Optional[str],
    last_id,
) -> dict:
    """The /teleop/replay/state document."""
    tl = timeline
    return {
        'bags': sorted(bags),
        'bag': bag,
        'duration': round(tl.duration, 3) if tl else 0.0,
        'position': round(tl.position(now), 3) if tl else 0.0,
        'playing': bool(tl and tl.playing),
        'rate': rate,
        'error': error,
        'last_id': last_id,
    }


__all__ = [
    'OPS',
    'MIN_RATE',
    'MAX_RATE',
    'param_specs',
    'list_bags',
    'command_id',
    'parse_command',
    'ReplayTimeline',
    'apply_command',
    'replay_state',
]
