"""Hand-session bags: write, read and md5-check ROS 1 .bag files with `rosbags` (no running ROS).

A session bag holds exactly what `rosbag record /leap_motion_input /system_mode` of a live Unity
session holds: /leap_motion_input (hand_teleop_msgs/Human_Orion, Unity world frame, metres,
frame_id "Unity") and /system_mode (std_msgs/String), with full connection headers
(topic, type, md5sum, message_definition, callerid, latching), so `rosbag play` and
`rostopic echo -b` treat it like a recorded bag.

The hand_teleop_msgs types are registered from the .msg files of src/hand_teleop_msgs/msg, so the
md5 sums are computed from the same definitions the build uses (and are checked against the
paper's originals: Human_Orion 68d6ddc9f4bdf28d17d047e58c8d08d8). The connection's
message_definition is genpy's `_full_text` when the built message module is importable
(byte-identical to what `rosbag record` stores), else the definition rosbags generates.

`check_bag_md5s()` is the gate of the playback tools (`check_playable()`: play_session.py and
session_replay_node): it refuses a bag whose topic types have md5 sums that differ from the
installed definitions, naming the topic. `read_raw()` gives the undecoded messages to publish.

The reference session src/hand_teleop_sessions/sessions/reference_session.bag (seed 1, the
simulator's scene, the control nodes' hand mapping and hands, bz2 chunks) is regenerated with the
command below (byte for byte on the machine that made it; elsewhere libm/SIMD rounding may differ in
the last bits of a float, so its test compares decoded values within a tolerance):

    source scripts/env.sh
    src/hand_teleop_sessions/scripts/generate_session.py --seed 1 \
        --scene src/hand_teleop_description/config/scene.yaml \
        --out src/hand_teleop_sessions/sessions/reference_session.bag --overwrite

(re-run it after changing the scene, the mapping in hand_teleop_control/config/arm.yaml or the planner).
"""

import importlib
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Optional, Sequence, Tuple

import numpy as np
from rosbags.rosbag1 import Reader, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from hand_teleop_common.vocabulary import HAND_TOPIC, SYSTEM_MODE_TOPIC

LEAP_TOPIC = HAND_TOPIC
MODE_TOPIC = SYSTEM_MODE_TOPIC
HUMAN_TYPE = 'hand_teleop_msgs/msg/Human_Orion'
HAND_TYPE = 'hand_teleop_msgs/msg/Hand_Orion'
STRING_TYPE = 'std_msgs/msg/String'
SESSION_TOPICS = {LEAP_TOPIC: HUMAN_TYPE, MODE_TOPIC: STRING_TYPE}
UNITY_FRAME_ID = 'Unity'
# The node that publishes Unity's topics into ROS (rosbridge-protocol endpoint); rosbag record
# stores the publisher's name as callerid.
DEFAULT_CALLERID = '/rosbridge_websocket'

# md5 sums of the paper's interfaces (reference/messages.md)
PAPER_MD5 = {
    'hand_teleop_msgs/msg/Human_Orion': '68d6ddc9f4bdf28d17d047e58c8d08d8',
    'hand_teleop_msgs/msg/Hand_Orion': '70f41cb3af7827caf205ea4ae0ba2ae6',
    'hand_teleop_msgs/msg/SModel_robot_output': '31ba91390a569c669af204c3d006a806',
    'hand_teleop_msgs/msg/SModel_robot_input': '4d0701156e580a420c48833f57bc83f3',
}


class SessionBagError(RuntimeError):
    """A bag cannot be used (missing topic, wrong type, md5 mismatch); the message says why."""


def default_msg_dir() -> Path:
    """hand_teleop_msgs/msg (the .msg files the bag's connection headers carry)."""
    from hand_teleop_common.paths import package_dir

    try:
        return package_dir('hand_teleop_msgs') / 'msg'
    except Exception as exc:  # pragma: no cover - depends on the install
        raise SessionBagError('cannot find hand_teleop_msgs/msg') from exc


def ros1_name(msgtype: str) -> str:
    """'pkg/msg/Type' -> 'pkg/Type' (the ROS 1 spelling used in bag headers)."""
    parts = msgtype.split('/')
    return f'{parts[0]}/{parts[-1]}' if len(parts) == 3 else msgtype


def rosbags_name(msgtype: str) -> str:
    """'pkg/Type' -> 'pkg/msg/Type' (the rosbags spelling)."""
    parts = msgtype.split('/')
    return f'{parts[0]}/msg/{parts[1]}' if len(parts) == 2 else msgtype


def make_typestore(msg_dir: Optional[Path] = None):
    """ROS 1 Noetic typestore plus the hand_teleop_msgs types from their .msg files."""
    ts = get_typestore(Stores.ROS1_NOETIC)
    msg_dir = Path(msg_dir) if msg_dir else default_msg_dir()
    types = {}
    for f in sorted(msg_dir.glob('*.msg')):
        types.update(get_types_from_msg(f.read_text(), f'hand_teleop_msgs/msg/{f.stem}'))
    ts.register(types)
    return ts


def _genpy_class(msgtype: str):
    pkg, name = ros1_name(msgtype).split('/')
    try:
        mod = importlib.import_module(f'{pkg}.msg')
        return getattr(mod, name)
    except Exception:
        return None


def installed_md5(msgtype: str, typestore=None) -> Optional[str]:
    """md5 of the installed (built) definition: genpy class if importable, else the typestore's."""
    cls = _genpy_class(msgtype)
    if cls is not None:
        return cls._md5sum
    ts = typestore or make_typestore()
    try:
        return ts.generate_msgdef(rosbags_name(msgtype))[1]
    except Exception:
        return None


def message_definition(msgtype: str, typestore) -> Tuple[str, str]:
    """(message_definition, md5sum) for a connection header, as rosbag record writes them."""
    msgdef, md5 = typestore.generate_msgdef(rosbags_name(msgtype))
    cls = _genpy_class(msgtype)
    if cls is not None and cls._md5sum == md5:
        msgdef = cls._full_text
    return msgdef, md5


def check_bag_md5s(
    path, topics: Optional[Sequence[str]] = None, typestore=None, require: Sequence[str] = ()
) -> Dict[str, str]:
    """Refuse a bag whose topics' md5 sums differ from the installed definitions.

    Checks every topic in `topics` (all topics if None) whose type is installed; a topic of an
    unknown type is refused too (playback could not advertise it correctly). Topics in
    `require` must be present. Returns {topic: md5}; raises SessionBagError naming the topic.
    """
    ts = typestore or make_typestore()
    result = {}
    with Reader(str(path)) as reader:
        seen = {}
        for conn in reader.connections:
            if topics is not None and conn.topic not in topics:
                continue
            seen.setdefault(conn.topic, []).append(conn)
        for topic in require:
            if topic not in seen:
                raise SessionBagError(f'bag {path} has no topic {topic}')
        for topic, conns in seen.items():
            for conn in conns:
                want = installed_md5(conn.msgtype, ts)
                if want is None:
                    raise SessionBagError(
                        f'topic {topic}: type {ros1_name(conn.msgtype)} is not installed; '
                        f'cannot check its md5 {conn.digest}'
                    )
                if conn.digest != want:
                    raise SessionBagError(
                        f'topic {topic}: md5 mismatch for {ros1_name(conn.msgtype)}: bag has '
                        f'{conn.digest}, installed definition has {want} (the bag was recorded '
                        f'with a different message definition)'
                    )
                result[topic] = conn.digest
    return result


def playback_topics(all_topics: bool = False) -> Optional[List[str]]:
    """Topics a session playback publishes: the session topics, or None (= every topic)."""
    return None if all_topics else list(SESSION_TOPICS)


def check_playable(path, all_topics: bool = False) -> Dict[str, str]:
    """The gate of every session playback (play_session.py, session_replay_node): the played
    topics' md5 sums must match the installed definitions and /leap_motion_input must be there.
    Returns {topic: md5}; raises SessionBagError naming the topic (other exceptions: unreadable)."""
    return check_bag_md5s(path, topics=playback_topics(all_topics), require=[LEAP_TOPIC])


def read_raw(path, topics: Optional[Iterable[str]] = None) -> List[Tuple[str, int, str, bytes]]:
    """[(topic, bag time ns, ROS 1 type, serialized message)] in time order, undecoded: what
    `rosbag play` publishes (header stamps as recorded, not re-stamped)."""
    topics = set(topics) if topics is not None else None
    with Reader(str(path)) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if not conns:
            return []
        return [
            (conn.topic, int(t_ns), ros1_name(conn.msgtype), bytes(raw))
            for conn, t_ns, raw in reader.messages(connections=conns)
        ]


def _stamp(ts, t_ns: int):
    Time = ts.types['builtin_interfaces/msg/Time']
    return Time(sec=int(t_ns // 1_000_000_000), nanosec=int(t_ns % 1_000_000_000))


def _vec3(ts, tname: str, v):
    v = [0.0, 0.0, 0.0] if v is None else v
    return ts.types[tname](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _f32(values) -> np.ndarray:
    return np.asarray([] if values is None else values, dtype=np.float32)


def make_hand(ts, sample: Optional[dict], seq: int, t_ns: int, frame_id: str = UNITY_FRAME_ID):
    """A Hand_Orion from a sample dict (keys as in session.HandSample.to_hand_fields());
    None or is_present False gives the default absent hand the Unity publisher sends."""
    Header = ts.types['std_msgs/msg/Header']
    H = ts.types[HAND_TYPE]
    s = sample or {}
    present = bool(s.get('is_present', False))
    return H(
        header=Header(seq=seq, stamp=_stamp(ts, t_ns), frame_id=frame_id),
        lmc_hand_id=int(s.get('lmc_hand_id', 0)) if present else 0,
        is_present=present,
        valid_gestures=False,
        time_visible=float(s.get('time_visible', 0.0)) if present else 0.0,
        confidence=float(s.get('confidence', 0.0)) if present else 0.0,
        roll=float(s.get('roll', 0.0)) if present else 0.0,
        pitch=float(s.get('pitch', 0.0)) if present else 0.0,
        yaw=float(s.get('yaw', 0.0)) if present else 0.0,
        grab_strength=float(s.get('grab_strength', 0.0)) if present else 0.0,
        pinch_strength=float(s.get('pinch_strength', 0.0)) if present else 0.0,
        palm_velocity=_f32(s.get('palm_velocity') if present else [0.0, 0.0, 0.0]),
        palm_center=_vec3(ts, 'geometry_msgs/msg/Point', s.get('palm_center') if present else None),
        palm_width=float(s.get('palm_width', 0.0)) if present else 0.0,
        sphere_radius=float(s.get('sphere_radius', 0.0)) if present else 0.0,
        sphere_center=_f32(s.get('sphere_center') if present else [0.0, 0.0, 0.0]),
        wrist_position=_f32(s.get('wrist_position') if present else [0.0, 0.0, 0.0]),
        to_string='',
        palm_normal=_vec3(ts, 'geometry_msgs/msg/Vector3', s.get('palm_normal') if present else None),
        palm_direction=_vec3(ts, 'geometry_msgs/msg/Vector3', s.get('palm_direction') if present else None),
    )


def make_human(
    ts,
    right: Optional[dict],
    seq: int,
    t_ns: int,
    frame_id_counter: int,
    fps: float,
    frame_id: str = UNITY_FRAME_ID,
    left: Optional[dict] = None,
):
    """A Human_Orion frame (right hand = `right`, left hand absent unless given)."""
    Header = ts.types['std_msgs/msg/Header']
    HO = ts.types[HUMAN_TYPE]
    n_hands = int(bool(right and right.get('is_present'))) + int(bool(left and left.get('is_present')))
    return HO(
        header=Header(seq=seq, stamp=_stamp(ts, t_ns), frame_id=frame_id),
        lmc_frame_id=int(frame_id_counter),
        nr_of_hands=n_hands,
        nr_of_fingers=5 * n_hands,
        nr_of_gestures=0,
        current_frames_per_second=float(fps),
        to_string='',
        right_hand=make_hand(ts, right, seq, t_ns, frame_id),
        left_hand=make_hand(ts, left, seq, t_ns, frame_id),
    )


class SessionWriter:
    """Writes a session bag (context manager). Times are ROS time in ns (int)."""

    def __init__(
        self,
        path,
        compression: Optional[str] = 'bz2',
        callerid: str = DEFAULT_CALLERID,
        typestore=None,
        overwrite: bool = False,
    ):
        self.path = Path(path)
        if overwrite and self.path.exists():
            self.path.unlink()
        self.ts = typestore or make_typestore()
        self.writer = Writer(self.path)
        if compression:
            fmt = {'bz2': Writer.CompressionFormat.BZ2, 'lz4': Writer.CompressionFormat.LZ4}.get(compression)
            if fmt is None:
                raise ValueError(f"compression must be 'bz2', 'lz4' or None, got {compression!r}")
            self.writer.set_compression(fmt)
        self.callerid = callerid
        self._conns = {}
        self._seq = {}

    def __enter__(self):
        self.writer.open()
        return self

    def __exit__(self, *exc):
        self.writer.close()
        return False

    def connection(self, topic: str, msgtype: str, latching: int = 0):
        conn = self._conns.get(topic)
        if conn is None:
            msgdef, md5 = message_definition(msgtype, self.ts)
            conn = self.writer.add_connection(
                topic, rosbags_name(msgtype), msgdef=msgdef, md5sum=md5, callerid=self.callerid, latching=latching
            )
            self._conns[topic] = conn
        return conn

    def write_msg(self, topic: str, msgtype: str, t_ns: int, msg):
        conn = self.connection(topic, msgtype)
        self.writer.write(conn, int(t_ns), self.ts.serialize_ros1(msg, rosbags_name(msgtype)))

    def next_seq(self, topic: str) -> int:
        self._seq[topic] = self._seq.get(topic, -1) + 1
        return self._seq[topic]

    def write_hand_frame(
        self,
        t_ns: int,
        stamp_ns: int,
        right: Optional[dict],
        lmc_frame_id: int,
        fps: float,
        left: Optional[dict] = None,
    ):
        msg = make_human(self.ts, right, self.next_seq(LEAP_TOPIC), stamp_ns, lmc_frame_id, fps, left=left)
        self.write_msg(LEAP_TOPIC, HUMAN_TYPE, t_ns, msg)

    def write_mode(self, t_ns: int, mode: str):
        self.write_msg(MODE_TOPIC, STRING_TYPE, t_ns, self.ts.types[STRING_TYPE](data=str(mode)))


def write_session(
    path,
    session,
    start_ns: int,
    compression: Optional[str] = 'bz2',
    callerid: str = DEFAULT_CALLERID,
    overwrite: bool = False,
) -> Path:
    """Write a planned session (session.Session) to `path`.

    Bag time of sample i = start_ns + t_i; the Human_Orion header stamp equals the bag time
    (the publisher's stamp; rosbag record's receive time would trail it by the transport delay).
    """
    path = Path(path)
    with SessionWriter(path, compression=compression, callerid=callerid, overwrite=overwrite) as w:
        # register both connections up front, like rosbag record subscribing to both topics
        w.connection(LEAP_TOPIC, HUMAN_TYPE)
        w.connection(MODE_TOPIC, STRING_TYPE)
        events = sorted(session.mode_events, key=lambda e: e[0])
        ei = 0
        for f in session.frames:
            while ei < len(events) and events[ei][0] <= f.t:
                w.write_mode(start_ns + int(round(events[ei][0] * 1e9)), events[ei][1])
                ei += 1
            t_ns = start_ns + int(round(f.t * 1e9))
            w.write_hand_frame(t_ns, t_ns, f.right.to_hand_fields(), f.frame_id, f.fps, left=f.left.to_hand_fields())
        for t, mode in events[ei:]:
            w.write_mode(start_ns + int(round(t * 1e9)), mode)
    return path


def iter_bag(
    path, topics: Optional[Iterable[str]] = None, typestore=None, sources=False
) -> Iterator[Tuple[str, int, object]]:
    """Yield (topic, bag_time_ns, message) in time order, deserialised with rosbags (with
    sources=True: (topic, bag_time_ns, message, publishing node's callerid or '')).

    Types unknown to the typestore are registered from the bag's own message definitions,
    so any recorded bag can be read. Topics not in the bag are skipped silently.
    """
    ts = typestore or make_typestore()
    topics = set(topics) if topics is not None else None
    with Reader(str(path)) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for c in conns:
            if c.msgtype not in ts.types:
                try:
                    ts.register(get_types_from_msg(c.msgdef.data, c.msgtype))
                except Exception:
                    pass
        conns = [c for c in conns if c.msgtype in ts.types]
        if not conns:
            return
        for conn, t_ns, raw in reader.messages(connections=conns):
            try:
                msg = ts.deserialize_ros1(raw, conn.msgtype)
            except Exception:
                continue  # a truncated/odd record must not abort a whole analysis
            if sources:
                yield conn.topic, t_ns, msg, str(getattr(getattr(conn, 'ext', None), 'callerid', '') or '')
            else:
                yield conn.topic, t_ns, msg


def bag_topics(path) -> Dict[str, Tuple[str, int]]:
    """{topic: (ros1 type, message count)}"""
    with Reader(str(path)) as reader:
        out = {}
        for c in reader.connections:
            typ, n = out.get(c.topic, (ros1_name(c.msgtype), 0))
            out[c.topic] = (typ, n + c.msgcount)
        return out


def stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def hand_dict(h) -> dict:
    """Plain-number view of a deserialised Hand_Orion (Unity frame)."""
    return dict(
        is_present=bool(h.is_present),
        grab_strength=float(h.grab_strength),
        pinch_strength=float(h.pinch_strength),
        lmc_hand_id=int(h.lmc_hand_id),
        time_visible=float(h.time_visible),
        palm_center=np.array([h.palm_center.x, h.palm_center.y, h.palm_center.z]),
        palm_velocity=np.asarray(h.palm_velocity, dtype=float),
        palm_normal=np.array([h.palm_normal.x, h.palm_normal.y, h.palm_normal.z]),
        palm_direction=np.array([h.palm_direction.x, h.palm_direction.y, h.palm_direction.z]),
    )


def read_session(path, typestore=None) -> Tuple[List[dict], List[Tuple[float, str]]]:
    """Read a session bag back: (hand frames, mode events).

    Each frame is a dict: t (bag time, s), stamp (header stamp, s), seq, lmc_frame_id, fps,
    frame_id, nr_of_hands, left, right (hand_dict of each hand). Mode events are
    (bag time s, mode string).
    """
    frames, modes = [], []
    for topic, t_ns, msg in iter_bag(path, [LEAP_TOPIC, MODE_TOPIC], typestore):
        if topic == MODE_TOPIC:
            modes.append((t_ns * 1e-9, msg.data))
            continue
        frames.append(
            dict(
                t=t_ns * 1e-9,
                stamp=stamp_ns(msg.header) * 1e-9,
                seq=int(msg.header.seq),
                lmc_frame_id=int(msg.lmc_frame_id),
                fps=float(msg.current_frames_per_second),
                frame_id=msg.header.frame_id,
                nr_of_hands=int(msg.nr_of_hands),
                left=hand_dict(msg.left_hand),
                right=hand_dict(msg.right_hand),
            )
        )
    return frames, modes
