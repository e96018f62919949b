"""Tests of session bags (hand_teleop_sessions.session_bag): write with rosbags, read back with rosbags
AND with Debian's python rosbag, md5 sums and connection headers as `rosbag record` writes them,
the md5 gate of the playback tool."""

import dataclasses
import hashlib
import os
import subprocess
import sys

import numpy as np
import pytest
from bag_compare import bag_differences
from rosbags.rosbag1 import Reader, Writer

from hand_teleop_sessions import session_bag as sb
from hand_teleop_sessions.plan import plan_session
from hand_teleop_sessions.scene import Scene

HUMAN_MD5 = '68d6ddc9f4bdf28d17d047e58c8d08d8'
STRING_MD5 = '992ce8a1687cec8c8bd883ec73ca41d1'
START_NS = 1_565_000_000_000_000_000
SCRIPTS = os.path.join(os.path.dirname(__file__), '..', '..', 'scripts')


@pytest.fixture(scope='module')
def session():
    return plan_session(Scene(), 3)


@pytest.fixture(scope='module')
def bag(session, tmp_path_factory):
    path = tmp_path_factory.mktemp('bags') / 'session.bag'
    sb.write_session(path, session, START_NS)
    return path


def test_typestore_md5s_match_the_papers():
    ts = sb.make_typestore()
    for name, md5 in sb.PAPER_MD5.items():
        assert ts.generate_msgdef(name)[1] == md5, name
    assert sb.installed_md5('hand_teleop_msgs/Human_Orion') == HUMAN_MD5
    assert sb.installed_md5('std_msgs/String') == STRING_MD5


def test_read_back_with_rosbags(bag, session):
    frames, modes = sb.read_session(bag)
    assert len(frames) == len(session.frames)
    assert [m for _, m in modes] == [m for _, m in session.mode_events]
    for (t, _), (tb, _) in zip(session.mode_events, modes):
        assert tb == pytest.approx(START_NS * 1e-9 + t, abs=1e-6)
    for f, s in zip(frames[::97], session.frames[::97]):
        assert f['frame_id'] == 'Unity'
        assert f['t'] == pytest.approx(START_NS * 1e-9 + s.t, abs=1e-6)
        assert f['stamp'] == pytest.approx(f['t'], abs=1e-9)
        assert f['lmc_frame_id'] == s.frame_id
        for side in ('left', 'right'):
            h, hs = f[side], s.hand(side)
            assert h['is_present'] == hs.is_present
            if hs.is_present:
                np.testing.assert_allclose(h['palm_center'], hs.palm_center, atol=1e-12)  # float64 Point
                np.testing.assert_allclose(h['palm_velocity'], hs.palm_velocity, atol=1e-6)  # float32[]
                assert h['grab_strength'] == pytest.approx(hs.grab_strength, abs=1e-6)
                assert len(h['palm_velocity']) == 3
    seqs = [f['seq'] for f in frames]
    assert seqs == list(range(len(frames)))
    assert all(f['nr_of_hands'] == int(f['left']['is_present']) + int(f['right']['is_present']) for f in frames)


def test_read_back_with_debian_rosbag(bag, session):
    import rosbag

    import hand_teleop_msgs.msg as htm

    with rosbag.Bag(str(bag)) as b:
        info = b.get_type_and_topic_info()
        assert info.topics['/leap_motion_input'].msg_type == 'hand_teleop_msgs/Human_Orion'
        assert info.topics['/leap_motion_input'].message_count == len(session.frames)
        assert info.topics['/system_mode'].msg_type == 'std_msgs/String'
        assert info.msg_types['hand_teleop_msgs/Human_Orion'] == HUMAN_MD5
        assert info.msg_types['std_msgs/String'] == STRING_MD5
        conns = {c.topic: c for c in b._connections.values()}
        c = conns['/leap_motion_input']
        # exactly the connection header rosbag record writes from a live publisher
        assert c.msg_def == htm.Human_Orion._full_text
        assert c.header['callerid'] == sb.DEFAULT_CALLERID.encode()
        assert c.header['latching'] == b'0'
        assert c.md5sum == HUMAN_MD5
        assert b.get_compression_info().compression == 'bz2'
        n = 0
        modes = []
        for topic, msg, t in b.read_messages():
            if topic == '/system_mode':
                modes.append(msg.data)
                continue
            assert msg._md5sum == HUMAN_MD5
            assert msg.header.frame_id == 'Unity'
            assert msg.header.stamp == t
            s = session.frames[n]
            if s.left.is_present:
                assert msg.left_hand.palm_center.x == pytest.approx(s.left.palm_center[0], abs=1e-12)
                assert msg.left_hand.grab_strength == pytest.approx(s.left.grab_strength, abs=1e-6)
            assert msg.right_hand.is_present == s.right.is_present
            n += 1
        assert n == len(session.frames)
        assert modes == ['reaching', 'manipulating/grasping']


def test_bag_is_small_and_deterministic(bag, session, tmp_path):
    assert os.path.getsize(bag) < 2 * 1024 * 1024
    again = tmp_path / 'again.bag'
    sb.write_session(again, plan_session(Scene(), 3), START_NS)
    assert hashlib.sha256(again.read_bytes()).digest() == hashlib.sha256(bag.read_bytes()).digest()


def test_lz4_and_uncompressed(tmp_path, session):
    import rosbag

    for comp in ('lz4', None):
        p = tmp_path / f'{comp}.bag'
        sb.write_session(p, session, START_NS, compression=comp)
        with rosbag.Bag(str(p)) as b:
            assert b.get_message_count() == len(session.frames) + len(session.mode_events)
    with pytest.raises(ValueError):
        sb.SessionWriter(tmp_path / 'x.bag', compression='zip')


def test_md5_check_accepts_good_bag(bag):
    md5s = sb.check_bag_md5s(bag, require=[sb.LEAP_TOPIC])
    assert md5s == {'/leap_motion_input': HUMAN_MD5, '/system_mode': STRING_MD5}


def _bad_bag(
    path, topic='/leap_motion_input', msgtype='hand_teleop_msgs/msg/Human_Orion', md5='0123456789abcdef0123456789abcdef'
):
    w = Writer(path)
    w.open()
    c = w.add_connection(topic, msgtype, msgdef='int32 lmc_frame_id\n', md5sum=md5, callerid='/old_unity')
    w.write(c, START_NS, b'\x01\x00\x00\x00')
    ok = w.add_connection('/system_mode', 'std_msgs/msg/String', msgdef='string data\n', md5sum=STRING_MD5)
    w.write(ok, START_NS, b'\x00\x00\x00\x00')
    w.close()
    return path


def test_md5_mismatch_refused_naming_the_topic(tmp_path):
    p = _bad_bag(tmp_path / 'bad.bag')
    with pytest.raises(sb.SessionBagError, match='/leap_motion_input.*md5 mismatch'):
        sb.check_bag_md5s(p)
    # only the listed topics are checked
    assert sb.check_bag_md5s(p, topics=['/system_mode']) == {'/system_mode': STRING_MD5}


def test_unknown_type_and_missing_topic_refused(tmp_path, bag):
    p = _bad_bag(tmp_path / 'unknown.bag', topic='/foo', msgtype='nobody_msgs/msg/Thing')
    with pytest.raises(sb.SessionBagError, match='/foo.*not installed'):
        sb.check_bag_md5s(p)
    with pytest.raises(sb.SessionBagError, match='no topic /joint_states'):
        sb.check_bag_md5s(bag, require=['/joint_states'])


def _run(script, *args):
    env = dict(os.environ)
    return subprocess.run(
        [sys.executable, os.path.join(SCRIPTS, script)] + [str(a) for a in args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )


def test_play_session_refuses_bad_md5(tmp_path, bag):
    p = _bad_bag(tmp_path / 'bad.bag')
    r = _run('play_session.py', p, '--check-only')
    assert r.returncode == 2
    assert '/leap_motion_input' in r.stderr and 'md5 mismatch' in r.stderr
    r = _run('play_session.py', bag, '--check-only')
    assert r.returncode == 0, r.stderr
    assert HUMAN_MD5 in r.stdout
    r = _run('play_session.py', tmp_path / 'missing.bag')
    assert r.returncode == 2


def test_play_command_line():
    sys.path.insert(0, SCRIPTS)
    try:
        import play_session
    finally:
        sys.path.remove(SCRIPTS)
    cmd = play_session.build_command(
        '/x.bag', rate=2.0, start=3.5, delay=1.0, topics=['/leap_motion_input', '/system_mode'], extra=['--clock']
    )
    assert cmd[:3] == ['rosbag', 'play', '/x.bag']
    assert cmd[cmd.index('--rate') + 1] == '2.0' and cmd[cmd.index('--start') + 1] == '3.5'
    assert cmd[cmd.index('--delay') + 1] == '1.0' and '--clock' in cmd
    assert cmd[-3:] == ['--topics', '/leap_motion_input', '/system_mode']  # --topics must come last


def test_generate_session_cli(tmp_path):
    out = tmp_path / 'gen.bag'
    r = _run('generate_session.py', '--seed', 5, '--out', out, '--canister', 0.5, 0.3, '--place', 0.6, -0.1)
    assert r.returncode == 0, r.stderr
    assert 'drop-outs' in r.stdout
    frames, modes = sb.read_session(out)
    assert len(frames) > 3000 and len(modes) == 2
    r = _run('generate_session.py', '--seed', 5, '--out', out)
    assert r.returncode == 1 and 'exists' in r.stderr
    # an unreachable canister is refused by the plan check
    r = _run('generate_session.py', '--seed', 5, '--out', tmp_path / 'far.bag', '--canister', 1.5, 0.0)
    assert r.returncode == 1 and 'plan check' in r.stderr
    assert not (tmp_path / 'far.bag').exists()


REFERENCE = os.path.join(os.path.dirname(__file__), '..', '..', 'sessions', 'reference_session.bag')
SIM_SCENE = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'hand_teleop_description', 'config', 'scene.yaml')


def test_reference_session_is_current(tmp_path):
    """The shipped reference session equals what its documented command regenerates (so it matches
    the current scene, mapping and planner); if this fails, run the command in session_bag's
    docstring. Compared by decoded content, not bytes: another CPU or numpy SIMD kernel rounds
    some float64 operations differently (bag_compare.FLOAT_ATOL)."""
    assert os.path.getsize(REFERENCE) < 2 * 1024 * 1024
    assert sb.check_bag_md5s(REFERENCE, require=[sb.LEAP_TOPIC, sb.MODE_TOPIC])
    out = tmp_path / 'regen.bag'
    r = _run('generate_session.py', '--seed', 1, '--scene', SIM_SCENE, '--out', out)
    assert r.returncode == 0, r.stderr
    diff = bag_differences(out, REFERENCE)
    assert not diff, (
        'reference_session.bag is stale: regenerate it (command in session_bag.py docstring):\n' + '\n'.join(diff)
    )


# ---- the comparison itself can fail --------------------------------------------------------------
def _rewrite(src, dst, edit):
    """Copy bag `src` to `dst` (same connections, bz2), passing each decoded message through
    edit(index, topic, t_ns, msg) -> (t_ns, msg), or None to leave it out."""
    ts = sb.make_typestore()
    w = Writer(dst)
    w.set_compression(Writer.CompressionFormat.BZ2)
    w.open()
    conns = {}
    with Reader(str(src)) as r:
        for c in r.connections:
            conns[c.id] = w.add_connection(
                c.topic,
                c.msgtype,
                msgdef=c.msgdef.data,
                md5sum=c.digest,
                callerid=c.ext.callerid,
                latching=c.ext.latching,
            )
        for i, (c, t_ns, raw) in enumerate(r.messages()):
            out = edit(i, c.topic, t_ns, ts.deserialize_ros1(raw, c.msgtype))
            if out is not None:
                w.write(conns[c.id], out[0], ts.serialize_ros1(out[1], c.msgtype))
    w.close()
    return dst


@pytest.fixture(scope='module')
def short_session(session):
    """The first 40 frames of the session (both mode events are written after them)."""
    return dataclasses.replace(session, frames=session.frames[:40])


@pytest.fixture(scope='module')
def short_bag(short_session, tmp_path_factory):
    path = tmp_path_factory.mktemp('short') / 'short.bag'
    sb.write_session(path, short_session, START_NS)
    return path


@pytest.mark.parametrize(
    'case, expect',
    [
        ('copy', None),
        ('palm_center_1ulp', None),  # the cross-machine rounding: accepted
        ('palm_center_0.9e-9', None),  # inside the stated tolerance (1e-9)
        ('palm_center_1.2e-9', 'palm_center.z'),  # just outside it
        ('palm_normal_1e-6', 'palm_normal.x'),
        ('grab_1ulp32', None),  # a float32 rounding flip
        ('grab_2ulp32', 'grab_strength'),
        ('velocity_1e-6', 'palm_velocity[1]'),  # float32[]
        ('stamp_1ns', 'header.stamp.nanosec'),
        ('bag_time_1ns', 'bag time'),
        ('frame_id', 'frame_id'),
        ('mode', 'data'),
        ('present', 'is_present'),
    ],
)
def test_bag_differences_catches_what_matters(short_bag, short_session, tmp_path, case, expect):
    bag = short_bag
    k = 1 + next(i for i, f in enumerate(short_session.frames) if f.left.is_present)  # mode 0 first

    def edit(i, topic, t_ns, m):
        if topic == sb.MODE_TOPIC:
            if case == 'mode' and i > 0:
                m.data = 'reaching'
            return t_ns, m
        if i != k:
            return t_ns, m
        h = m.left_hand
        if case == 'palm_center_1ulp':
            h.palm_center.z = float(np.nextafter(h.palm_center.z, 1.0))
        elif case.startswith('palm_center_'):
            h.palm_center.z += float(case.split('_')[-1])
        elif case == 'palm_normal_1e-6':
            h.palm_normal.x -= 1e-6
        elif case.startswith('grab_'):
            g = np.float32(h.grab_strength)
            for _ in range(int(case[5])):
                g = np.nextafter(g, np.float32(2.0))
            h.grab_strength = float(g)
        elif case == 'velocity_1e-6':
            h.palm_velocity = h.palm_velocity + np.array([0.0, 1e-6, 0.0], dtype=np.float32)
        elif case == 'stamp_1ns':
            m.header.stamp.nanosec += 1
        elif case == 'bag_time_1ns':
            t_ns += 1
        elif case == 'frame_id':
            m.header.frame_id = 'world'
        elif case == 'present':
            m.right_hand.is_present = not m.right_hand.is_present
        return t_ns, m

    other = _rewrite(bag, tmp_path / f'{case}.bag', edit)
    diff = bag_differences(bag, other)
    if expect is None:
        assert diff == []
    else:
        assert len(diff) == 1 and expect in diff[0], diff
        assert diff[0].startswith(f'message {k} (') or case == 'mode', diff


def test_bag_differences_catches_structure(short_bag, short_session, tmp_path):
    bag = short_bag
    n = sum(1 for _ in sb.read_raw(bag))
    _rewrite(bag, tmp_path / 'short.bag', lambda i, topic, t, m: None if i == n - 1 else (t, m))
    diff = bag_differences(bag, tmp_path / 'short.bag')
    assert len(diff) == 1 and diff[0].startswith('message counts differ'), diff
    lz4 = tmp_path / 'lz4.bag'
    sb.write_session(lz4, short_session, START_NS, compression='lz4')
    diff = bag_differences(bag, lz4)
    assert len(diff) == 1 and diff[0].startswith('chunk compression differ'), diff
    other_caller = tmp_path / 'caller.bag'
    sb.write_session(other_caller, short_session, START_NS, callerid='/recorder')
    diff = bag_differences(bag, other_caller)
    assert len(diff) == 1 and diff[0].startswith('connections differ'), diff
