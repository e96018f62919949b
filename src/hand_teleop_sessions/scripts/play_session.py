#!/usr/bin/env python3
"""Play a hand session bag (a generated one, the reference session, or a user's own recording)
into the live system (sim or real): checks the md5 sums, then execs `rosbag play`.

    play_session.py BAG [--rate R] [--start S] [--delay D] [--all-topics] [-- extra rosbag args]

Only the session topics (/leap_motion_input, /system_mode) are played by default, so a recorded
run bag (which also holds /joint_states, /joint_speed, ...) can be replayed as a session
without fighting the live drivers; --all-topics plays everything (then every topic is checked).
A topic whose message md5 differs from the installed definition is refused with an error naming
it (exit status 2), as is a bag without /leap_motion_input. rosbag play shows its progress line.
"""

import argparse
import os
import shutil
import sys

from hand_teleop_sessions import session_bag


def build_command(bag, rate=1.0, start=0.0, delay=0.0, topics=None, extra=()):
    cmd = ['rosbag', 'play', bag, '--rate', repr(float(rate)), '--start', repr(float(start))]
    if delay > 0:
        cmd += ['--delay', repr(float(delay))]
    cmd += list(extra)
    if topics:
        cmd += ['--topics'] + list(topics)
    return cmd


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    extra = []
    if '--' in argv:
        i = argv.index('--')
        argv, extra = argv[:i], argv[i + 1 :]
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('bag')
    ap.add_argument('--rate', type=float, default=1.0, help='playback rate factor (1 = real time)')
    ap.add_argument('--start', type=float, default=0.0, help='start offset into the bag, s')
    ap.add_argument(
        '--delay',
        type=float,
        default=0.0,
        help='s to wait after advertising before publishing (lets subscribers connect)',
    )
    ap.add_argument('--all-topics', action='store_true', help='play every topic of the bag')
    ap.add_argument('--check-only', action='store_true', help='check the md5 sums and exit')
    a = ap.parse_args(argv)
    if not (a.rate > 0):
        ap.error('--rate must be > 0')
    if a.start < 0:
        ap.error('--start must be >= 0')
    if not os.path.isfile(a.bag):
        print(f'play_session: no such bag: {a.bag}', file=sys.stderr)
        return 2
    topics = session_bag.playback_topics(a.all_topics)
    try:
        md5s = session_bag.check_playable(a.bag, all_topics=a.all_topics)
    except session_bag.SessionBagError as e:
        print(f'play_session: refusing {a.bag}: {e}', file=sys.stderr)
        return 2
    except Exception as e:  # unreadable / not a bag
        print(f'play_session: cannot read {a.bag}: {e}', file=sys.stderr)
        return 2
    for t, m in sorted(md5s.items()):
        print(f'play_session: {t} md5 {m} ok')
    if a.check_only:
        return 0
    cmd = build_command(a.bag, a.rate, a.start, a.delay, topics, extra)
    if shutil.which(cmd[0]) is None:
        print('play_session: rosbag not found on PATH (source scripts/env.sh)', file=sys.stderr)
        return 2
    print('play_session: ' + ' '.join(cmd), flush=True)
    os.execvp(cmd[0], cmd)


if __name__ == '__main__':
    sys.exit(main())
