#!/usr/bin/env python3
"""rostest of session_replay_node on the reference session: listing and refusing bags (unknown
names, paths, md5 mismatch), play with the recorded stamps and the mode in effect, pause (silence,
the arm comes to rest), seek (silence for the gap, then the frames of the new position, and the
arm moves by the hand motion after the seek point, not by the jump), rate, stop, end of bag."""

import json
import os
import time
import unittest

import numpy as np
import rospy
import rostest
from rosbags.rosbag1 import Writer
from std_msgs.msg import String

from hand_teleop_msgs.msg import Human_Orion
from hand_teleop_sessions import session_bag
from hand_teleop_testing.teleop_test_utils import FakeArm, Recorder, all_zero, wait_connected, wait_for

BAG = 'reference_session.bag'
REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'sessions', BAG)
T0 = 1565000000.0  # stamp of the reference session's first frame
BAD_DIR = '/tmp/hand_teleop_replay_test_bags'
STRING_MD5 = '992ce8a1687cec8c8bd883ec73ca41d1'
GAP = 0.75  # config/session_replay.yaml seek_gap


def write_bad_bag(path):
    """A bag whose /leap_motion_input md5 is not the installed Human_Orion's."""
    if os.path.exists(path):
        os.unlink(path)
    w = Writer(path)
    w.open()
    c = w.add_connection(
        '/leap_motion_input',
        'hand_teleop_msgs/msg/Human_Orion',
        msgdef='int32 lmc_frame_id\n',
        md5sum='0123456789abcdef0123456789abcdef',
        callerid='/old_unity',
    )
    w.write(c, int(T0 * 1e9), b'\x01\x00\x00\x00')
    ok = w.add_connection('/system_mode', 'std_msgs/msg/String', msgdef='string data\n', md5sum=STRING_MD5)
    w.write(ok, int(T0 * 1e9), b'\x00\x00\x00\x00')
    w.close()


class SessionReplayTest(unittest.TestCase):
    next_id = 0

    @classmethod
    def setUpClass(cls):
        os.makedirs(BAD_DIR, exist_ok=True)
        write_bad_bag(os.path.join(BAD_DIR, 'bad_md5.bag'))
        rospy.init_node('session_replay_test')
        cls.arm = FakeArm()
        cls.frames = Recorder('/leap_motion_input', Human_Orion)
        cls.modes = Recorder('/system_mode', String)
        cls.states = Recorder('/teleop/replay/state', String)
        cls.cmd_pub = rospy.Publisher('/teleop/replay/command', String, queue_size=10)
        wait_connected(
            'session_replay_node',
            cls.cmd_pub,
            cls.frames.sub,
            (cls.arm.sub, 2),
            ready=lambda: cls.states.since(0.0),
            timeout=30.0,
        )

    def state(self):
        return json.loads(self.states.since(0.0)[-1].data)

    def command(self, **cmd):
        """Send a command; the first state that echoes its id (the node handled it)."""
        SessionReplayTest.next_id += 1
        cmd['id'] = self.next_id
        t0 = time.monotonic()
        self.cmd_pub.publish(String(data=json.dumps(cmd)))

        def handled():
            return [st for st in (json.loads(m.data) for m in self.states.since(t0)) if st.get('last_id') == cmd['id']]

        self.assertTrue(wait_for(handled, 3.0), 'no state after %s' % cmd)
        time.sleep(0.05)
        return handled()[0]

    def stamps(self, t0):
        return [m.header.stamp.to_sec() - T0 for m in self.frames.since(t0)]

    def wait_bag_time(self, t_bag, timeout):
        self.assertTrue(
            wait_for(
                lambda: self.frames.since(0.0) and self.frames.since(0.0)[-1].header.stamp.to_sec() - T0 >= t_bag,
                timeout,
            ),
            'playback did not reach %.1f s' % t_bag,
        )

    def test_sequence(self):
        st = self.state()
        self.assertIn(BAG, st['bags'])
        self.assertIn('bad_md5.bag', st['bags'])
        self.assertEqual((st['bag'], st['playing']), (None, False))

        # Refused: no bag yet, names not listed, paths, an md5 mismatch (naming the topic).
        self.assertIn('no bag loaded', self.command(op='play')['error'])
        self.assertIn('no bag', self.command(op='load', bag='nope.bag')['error'])
        self.assertIsNotNone(self.command(op='load', bag='../sessions/' + BAG)['error'])
        self.assertIsNotNone(self.command(op='load', bag='/etc/passwd')['error'])
        st = self.command(op='load', bag='bad_md5.bag')
        self.assertIn('/leap_motion_input', st['error'])
        self.assertIn('md5', st['error'])
        self.assertIsNone(st['bag'])
        self.assertIsNotNone(self.command(op='rate', rate=10)['error'])
        self.assertIsNotNone(self.command(op='warp')['error'])
        self.assertEqual(self.frames.since(0.0), [], 'nothing may be played by refused commands')

        st = self.command(op='load', bag=BAG)
        self.assertIsNone(st['error'])
        self.assertEqual((st['bag'], st['playing'], st['position']), (BAG, False, 0.0))
        raw = session_bag.read_raw(REFERENCE, session_bag.playback_topics())
        n_bag = len(raw)
        self.assertAlmostEqual(st['duration'], (raw[-1][1] - raw[0][1]) * 1e-9, delta=1e-3)

        # Play from 26.5 s: the mode in effect there comes first, stamps are the recorded ones.
        self.command(op='seek', t=26.5)
        p_start = self.arm.tool()[:3, 3]
        t_play = time.monotonic()
        self.assertTrue(self.command(op='play')['playing'])
        self.wait_bag_time(32.8, 15.0)
        self.assertEqual([m.data for m in self.modes.since(t_play)][:1], ['manipulating/grasping'])
        s = self.stamps(t_play)
        self.assertTrue(26.5 <= s[0] < 26.52, s[0])
        self.assertTrue(np.all(np.diff(s) > 0.0))
        n_expected = (s[-1] - s[0]) * n_bag / st['duration']
        self.assertAlmostEqual(len(s), n_expected, delta=0.05 * n_expected)
        self.assertGreater(self.state()['position'], 32.0)
        # The hand moved ~0.36 m between 27.4 and 32.4 s: the arm followed it.
        self.assertGreater(np.linalg.norm(self.arm.tool()[:3, 3] - p_start), 0.1)

        # Seek forward to 34.0 s while playing (the hand is at rest at 32.8 .. 33.4 s): the hand there
        # is 3.6 cm lower and moves down another ~6 cm. The arm must move by that motion only
        # (re-anchored after the gap), not by the jump.
        last_before = self.frames.since(0.0)[-1]
        t_seek = time.monotonic()
        self.command(op='seek', t=34.0)
        # The arm's reference is taken when the first frame after the seek arrives: by then (after
        # the gap) the arm has made up any lag of the motion before the seek and is at rest.
        self.assertTrue(
            wait_for(
                lambda: any(t >= t_seek and m.header.stamp.to_sec() - T0 >= 34.0 for t, m in list(self.frames.msgs)),
                10.0,
            )
        )
        p_a = self.arm.tool()[:3, 3]
        self.wait_bag_time(36.5, 10.0)
        # Frames published before the seek may still arrive after t_seek; the gap is measured from
        # the last of them to the first frame of the new position.
        arrivals = [(t, m) for t, m in self.frames.msgs if t >= t_seek]
        after_i = next(i for i, (t, m) in enumerate(arrivals) if m.header.stamp.to_sec() - T0 >= 34.0)
        self.assertTrue(all(m.header.stamp.to_sec() - T0 < 33.6 for _, m in arrivals[:after_i]))
        t_last = arrivals[after_i - 1][0] if after_i > 0 else max(t for t, m in self.frames.msgs if t < t_seek)
        t_first, first = arrivals[after_i]
        self.assertGreater(t_first - t_last, GAP - 0.2, 'the first frame after a seek must wait for the gap')
        self.assertTrue(34.0 <= first.header.stamp.to_sec() - T0 < 34.02)
        after = [m for _, m in arrivals[after_i:]]
        y = [m.left_hand.palm_center.y for m in after]
        hand_dz = y[-1] - y[0]  # Unity +y = base_link +z
        jump = y[0] - last_before.left_hand.palm_center.y
        self.assertLess(jump, -0.02, 'the seek should make the hand jump (test premise)')
        self.assertLess(hand_dz, -0.04, 'the hand should move down after 34 s (test premise)')
        time.sleep(0.5)
        dz = self.arm.tool()[2, 3] - p_a[2]
        print('seek: arm dz %.4f m, hand after the seek %.4f m, jump %.4f m' % (dz, hand_dz, jump), flush=True)
        # (measured: 0.2 mm off with the gap, 11 mm off without it)
        self.assertAlmostEqual(
            dz, hand_dz, delta=0.005, msg='arm dz %.3f m, hand after the seek %.3f m, jump %.3f m' % (dz, hand_dz, jump)
        )

        # Pause at rest (36.5 .. 40 s): silence, the arm comes to rest, the position holds; play resumes.
        st = self.command(op='pause')
        self.assertFalse(st['playing'])
        t_pause = time.monotonic()
        time.sleep(1.0)
        self.assertEqual(self.frames.since(t_pause + 0.2), [], 'frames after the pause')
        self.assertAlmostEqual(self.state()['position'], st['position'], delta=1e-3)
        cmds = [c for c in self.arm.since(t_pause + 0.6)]
        self.assertTrue(cmds and all_zero(cmds), 'the arm must come to rest when paused')
        t_resume = time.monotonic()
        self.assertTrue(self.command(op='play')['playing'])
        self.assertTrue(wait_for(lambda: self.frames.since(t_resume), 2.0))
        resumed = self.stamps(t_resume)[0]
        self.assertAlmostEqual(resumed, st['position'] + 0.0, delta=0.1)

        # Seek backwards while playing: silence for the gap, then the earlier frames again.
        t_back = time.monotonic()
        self.command(op='seek', t=30.0)
        self.assertTrue(wait_for(lambda: any(30.0 <= x < 30.1 for x in self.stamps(t_back)), 5.0))
        arr = [t for t, m in self.frames.msgs if t >= t_back]
        back = [m.header.stamp.to_sec() - T0 for t, m in self.frames.msgs if t >= t_back]
        first = next(i for i, x in enumerate(back) if x < 31.0)
        self.assertTrue(all(x > 36.0 for x in back[:first]))
        prev_arrival = arr[first - 1] if first > 0 else None
        if prev_arrival is not None:
            self.assertGreater(arr[first] - prev_arrival, GAP - 0.2, 'no gap before the backward seek')
        self.assertEqual(self.modes.since(t_back)[-1].data, 'manipulating/grasping')

        # Rate 2: the position advances about twice as fast as the wall clock.
        self.command(op='rate', rate=2.0)
        time.sleep(0.3)
        p0, w0 = self.state()['position'], time.monotonic()
        time.sleep(2.0)
        p1, w1 = self.state()['position'], time.monotonic()
        self.assertAlmostEqual((p1 - p0) / (w1 - w0), 2.0, delta=0.5)
        self.assertEqual(self.state()['rate'], 2.0)
        self.command(op='rate', rate=1.0)

        # Stop: silence, position 0, the bag stays loaded.
        st = self.command(op='stop')
        t_stop = time.monotonic()
        self.assertEqual((st['playing'], st['position'], st['bag']), (False, 0.0, BAG))
        time.sleep(0.6)
        self.assertEqual(self.frames.since(t_stop + 0.2), [])

        # End of the bag: playback stops at the duration.
        self.command(op='seek', t=44.0)
        self.command(op='play')
        self.assertTrue(wait_for(lambda: not self.state()['playing'], 5.0))
        st = self.state()
        self.assertAlmostEqual(st['position'], st['duration'], delta=1e-3)
        self.assertGreater(max(self.stamps(t_stop)), 44.6)


if __name__ == '__main__':
    rostest.rosrun('hand_teleop_sessions', 'session_replay', SessionReplayTest)
