"""Unit tests of session_replay: the replay timeline (play / pause / seek / rate / stop, the gap
and mode re-publication after a jump), the command parser, the bag listing, and the shared
playback gate in session_bag (check_playable / read_raw on the reference session)."""

import json
import os

import pytest

from hand_teleop_common.params import validate
from hand_teleop_sessions import session_bag as sb
from hand_teleop_sessions.session_replay import ReplayTimeline, command_id, list_bags, param_specs, parse_command

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, '..', '..', 'sessions', 'reference_session.bag')
MODE, HAND = '/system_mode', '/leap_motion_input'


def timeline(gap=0.75):
    msgs = [(0.0, MODE, 'reaching')] + [(0.01 * i, HAND, i) for i in range(1001)] + [(5.0, MODE, 'manip')]
    return ReplayTimeline(msgs, MODE, gap)


def run(tl, t0, t1, dt=0.005):
    out, t = [], t0
    while t <= t1 + 1e-9:
        out += [(t, m) for m in tl.due(t)]
        t += dt
    return out


def test_plays_in_real_time_and_ends():
    tl = timeline()
    tl.play(100.0)
    first = run(tl, 100.0, 100.0)
    assert [m[1] for _, m in first] == [MODE, HAND]
    out = run(tl, 100.005, 110.1)
    hands = [(t, m[2]) for t, m in out if m[1] == HAND]
    assert len(hands) == 1000
    assert all(abs((t - 100.0) - 0.01 * i) <= 0.006 for t, i in hands)
    assert not tl.playing and tl.position(110.1) == pytest.approx(10.0)
    last = out[-1][0]
    # play again at the end: from the start, after the gap
    tl.play(110.1)
    assert run(tl, 110.1, last + 0.74) == []
    again = run(tl, last + 0.75, last + 0.8)
    assert [m for _, m in again[:2]] == [(0.0, MODE, 'reaching'), (0.0, HAND, 0)]


def test_pause_stops_publishing_and_resume_continues_without_gap():
    tl = timeline()
    tl.play(0.0)
    run(tl, 0.0, 1.0)
    tl.pause(1.0)
    assert run(tl, 1.0, 3.0) == []
    assert tl.position(3.0) == pytest.approx(1.0, abs=0.006)
    tl.play(3.0)
    out = run(tl, 3.0, 3.05)
    assert out and out[0][1][1] == HAND and out[0][1][2] in (100, 101)  # no mode, no gap


def test_seek_holds_for_the_gap_then_republishes_the_mode():
    tl = timeline(gap=0.75)
    tl.play(0.0)
    run(tl, 0.0, 6.0)  # past the mode change at 5 s
    tl.seek(2.0, 6.0)
    assert tl.position(6.5) == pytest.approx(2.0)
    assert run(tl, 6.0, 6.74) == []  # silence: last frame at 6.0
    out = run(tl, 6.75, 6.8)
    assert out[0][1] == (0.0, MODE, 'reaching')  # the mode in effect at 2 s
    assert out[1][1][2] == 200
    last = out[-1][0]
    # seek forward past the mode change
    tl.seek(7.0, 7.0)
    out = run(tl, 7.0, 7.8)
    assert out[0][1][2] == 'manip' and out[1][1][2] == 700
    assert out[0][0] >= last + 0.75 - 1e-9


def test_seek_while_paused_keeps_the_gap_on_play():
    tl = timeline()
    tl.play(0.0)
    run(tl, 0.0, 1.0)
    tl.pause(1.0)
    tl.seek(3.0, 1.1)
    tl.play(1.2)
    assert run(tl, 1.2, 1.74) == []
    assert run(tl, 1.75, 1.76)


def test_rate_and_stop():
    tl = timeline()
    tl.play(0.0)
    run(tl, 0.0, 1.0)
    tl.set_rate(2.0, 1.0)
    out = run(tl, 1.005, 2.0)
    assert tl.position(2.0) == pytest.approx(3.0, abs=0.011)
    assert len([m for _, m in out if m[1] == HAND]) == pytest.approx(200, abs=2)
    tl.stop(2.0)
    assert not tl.playing and tl.position(2.0) == 0.0
    assert run(tl, 2.0, 3.0) == []


def test_next_due_follows_the_rate():
    tl = timeline()
    assert tl.next_due(0.0) is None
    tl.play(10.0)
    tl.due(10.0)
    assert tl.next_due(10.0) == pytest.approx(10.01)
    tl.set_rate(0.5, 10.0)
    assert tl.next_due(10.0) == pytest.approx(10.02)


def test_parse_command():
    assert parse_command('{"op":"load","bag":"a.bag"}') == {'op': 'load', 'bag': 'a.bag'}
    assert parse_command('{"op":"seek","t":3}') == {'op': 'seek', 't': 3.0}
    assert parse_command('{"op":"rate","rate":0.1}') == {'op': 'rate', 'rate': 0.1}
    assert parse_command('{"op":"play","extra":1}') == {'op': 'play'}
    assert parse_command('{"op":"seek","t":3,"id":7}') == {'op': 'seek', 't': 3.0, 'id': 7}
    for bad, what in (
        ('x', 'JSON'),
        ('[]', 'op'),
        ('{"op":"jump"}', 'op'),
        ('{"op":"load","bag":"../etc/passwd"}', 'bag'),
        ('{"op":"load","bag":"/tmp/x.bag"}', 'bag'),
        ('{"op":"load"}', 'bag'),
        ('{"op":"seek","t":-1}', 't'),
        ('{"op":"seek","t":"1"}', 't'),
        ('{"op":"seek","t":NaN}', 't'),
        ('{"op":"rate","rate":5}', 'rate'),
        ('{"op":"rate","rate":true}', 'rate'),
        (None, 'JSON'),
        ('{"op":"play","id":[1]}', 'id'),
        ('{"op":"play","id":true}', 'id'),
    ):
        with pytest.raises(ValueError, match=what):
            parse_command(bad)


def test_command_id_is_echoed_even_for_refused_commands():
    assert command_id('{"op":"jump","id":"a1"}') == 'a1'
    assert command_id('{"op":"play","id":3}') == 3
    for text in ('x', '[]', '{"op":"play"}', '{"id":true}', '{"id":1.5}', '{"id":"%s"}' % ('x' * 65), None):
        assert command_id(text) is None


def test_params():
    ns = validate(param_specs(), {})
    assert ns.session_dirs == ('sessions',) and ns.seek_gap >= 0.6
    with pytest.raises(ValueError, match='seek_gap'):
        validate(param_specs(), {'seek_gap': 0.2})
    with pytest.raises(ValueError, match='session_dirs'):
        validate(param_specs(), {'session_dirs': []})


def test_list_bags(tmp_path):
    a, b = tmp_path / 'a', tmp_path / 'b'
    a.mkdir()
    b.mkdir()
    (a / 'one.bag').write_bytes(b'')
    (a / 'notes.txt').write_text('x')
    (b / 'one.bag').write_bytes(b'')
    (b / 'two.bag').write_bytes(b'')
    (b / 'dir.bag').mkdir()
    bags = list_bags([str(a), str(b), str(tmp_path / 'missing')])
    assert bags == {'one.bag': str(a / 'one.bag'), 'two.bag': str(b / 'two.bag')}


def test_reference_session_is_playable_and_raw_messages_are_ordered():
    md5s = sb.check_playable(REFERENCE)
    assert set(md5s) == {HAND, MODE}
    raw = sb.read_raw(REFERENCE, sb.playback_topics())
    counts = sb.bag_topics(REFERENCE)
    assert len(raw) == counts[HAND][1] + counts[MODE][1] > 1000
    ts = [t for _, t, _, _ in raw]
    assert ts == sorted(ts)
    assert {(topic, typ) for topic, _, typ, _ in raw} == {
        (HAND, 'hand_teleop_msgs/Human_Orion'),
        (MODE, 'std_msgs/String'),
    }
    assert sb.playback_topics(all_topics=True) is None
    json.dumps([t for t, _ in md5s.items()])


def test_the_gap_applies_across_bags():
    tl = timeline()
    tl.play(0.0)
    run(tl, 0.0, 1.0)
    tl2 = ReplayTimeline([(0.0, HAND, 'x')], MODE, 0.75, last_published=tl.last_published)
    tl2.play(1.0)
    assert run(tl2, 1.0, 1.7) == []
    assert run(tl2, 1.75, 1.8)
