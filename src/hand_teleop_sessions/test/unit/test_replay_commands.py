"""What session_replay_node does with a parsed command and what it reports, without ROS."""

import pytest

from hand_teleop_sessions.session_replay import ReplayTimeline, apply_command, parse_command, replay_state

MODE, HAND = '/system_mode', '/leap_motion_input'


def timeline():
    return ReplayTimeline([(0.0, MODE, 'reaching')] + [(0.01 * i, HAND, i) for i in range(301)], MODE, 0.75)


@pytest.mark.parametrize('op', ['play', 'pause', 'stop', 'seek'])
def test_timeline_commands_need_a_bag(op):
    cmd = parse_command('{"op": "seek", "t": 1}' if op == 'seek' else '{"op": "%s"}' % op)
    with pytest.raises(ValueError, match=f'{op}: no bag loaded'):
        apply_command(None, cmd, 1.0, 0.0)


def test_rate_is_kept_without_a_bag_and_applied_to_a_loaded_one():
    assert apply_command(None, parse_command('{"op": "rate", "rate": 2}'), 1.0, 0.0) == 2.0
    tl = timeline()
    assert apply_command(tl, parse_command('{"op": "rate", "rate": 0.5}'), 1.0, 0.0) == 0.5
    assert tl.rate == 0.5


def test_play_seek_pause_stop_drive_the_timeline():
    tl = timeline()
    assert apply_command(tl, {'op': 'play'}, 1.0, 10.0) == 1.0 and tl.playing
    apply_command(tl, {'op': 'seek', 't': 2.0}, 1.0, 10.0)
    apply_command(tl, {'op': 'pause'}, 1.0, 10.5)
    assert not tl.playing and tl.position(11.0) == 2.5
    apply_command(tl, {'op': 'stop'}, 1.0, 12.0)
    assert tl.position(12.0) == 0.0


def test_load_is_the_nodes():
    with pytest.raises(ValueError, match='node'):
        apply_command(timeline(), {'op': 'load', 'bag': 'a.bag'}, 1.0, 0.0)


def test_state_without_and_with_a_bag():
    assert replay_state({'b.bag': '/x/b.bag', 'a.bag': '/x/a.bag'}, None, None, 0.0, 1.0, None, None) == {
        'bags': ['a.bag', 'b.bag'],
        'bag': None,
        'duration': 0.0,
        'position': 0.0,
        'playing': False,
        'rate': 1.0,
        'error': None,
        'last_id': None,
    }
    tl = timeline()
    tl.seek(1.23456, 0.0)
    state = replay_state(['a.bag'], 'a.bag', tl, 0.0, 2.0, 'oops', 7)
    assert state == {
        'bags': ['a.bag'],
        'bag': 'a.bag',
        'duration': 3.0,
        'position': 1.235,
        'playing': False,
        'rate': 2.0,
        'error': 'oops',
        'last_id': 7,
    }
