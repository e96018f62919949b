#!/usr/bin/env python3
"""System test (issue 6, item 5 a/b/e): closed-loop pick-and-place on the simulated cell.

The whole graph runs (the bringup, sim:=true); a hand session is played with `rosbag play` at
real time, and the outcome is judged on the simulator's ground truth only: the canister centre
rises >= 5 cm above its start for >= 2 s, and then ends standing within 3 cm (x-y) of the scene's
place target (/sim/place_target). The limits invariant (judge / systest_ros) is checked over the
whole run. The graph under test and the player run under SCHED_FIFO (systest_ros.realtime_priority:
a starved node trips the stale-input stops, which brake harder than a_max on purpose).

Arguments (rostest args="..."):
  --session reference      play the repository's reference session bag (item a)
  --generate SEED          setup: write the running simulator's scene (its /ur5_sim parameters:
                           the .test file moves the canister and the target) to /tmp and generate
                           a session for it with generate_session.py --seed SEED (item b)
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import judge  # noqa: E402
import systest_ros as sr  # noqa: E402

SCENE_KEYS = (
    'table_height',
    'q0',
    'canister_xy',
    'canister_yaw',
    'canister_radius',
    'canister_height',
    'canister_mass',
    'canister_friction',
    'place_target_xyz',
)


def generate_for_running_scene(seed, out_dir):
    """Scene YAML from the simulator's parameters + a session bag for it; returns the bag path."""
    scene = {k: rospy.get_param('/ur5_sim/' + k) for k in SCENE_KEYS if rospy.has_param('/ur5_sim/' + k)}
    scene_path = os.path.join(out_dir, 'scene.yaml')
    with open(scene_path, 'w') as f:
        yaml.safe_dump(scene, f)
    bag = os.path.join(out_dir, 'session_seed%d.bag' % seed)
    tool = os.path.join(sr.workspace_root(), 'src', 'hand_teleop_sessions', 'scripts', 'generate_session.py')
    res = subprocess.run(
        [sys.executable, tool, '--seed', str(seed), '--scene', scene_path, '--out', bag, '--overwrite'],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=300,
    )
    rospy.loginfo('generate_session: %s', res.stdout.strip())
    if res.returncode != 0:
        raise AssertionError(
            'generate_session.py failed (exit %d) for scene %s: %s' % (res.returncode, scene, res.stdout)
        )
    return bag


class PickAndPlace(unittest.TestCase):
    args = None

    def test_pick_and_place(self):
        a = self.args
        tmp = tempfile.mkdtemp(prefix='hand_teleop_systest_')
        truth = sr.TruthLog()
        sr.wait_for_cell(truth)
        if a.generate is not None:
            bag = generate_for_running_scene(a.generate, tmp)
        else:
            bag = sr.reference_session()
            self.assertTrue(os.path.isfile(bag), 'reference session bag missing: %s' % bag)
        rospy.loginfo('playing %s', bag)
        sr.realtime_priority()
        time.sleep(1.0)  # a little truth before the session: the canister's rest height
        player = sr.SessionPlayer(bag, rate=1.0, log_path=os.path.join(tmp, 'rosbag_play.log'))
        player.realtime_priority()
        player.wait(timeout=a.timeout)
        time.sleep(a.settle)
        d = truth.arrays()
        truth.close()
        dump = os.path.join(tmp, 'truth.npz')
        np.savez(dump, target=np.array(truth.target or (np.nan,) * 3), **d)
        rospy.loginfo('ground truth saved to %s', dump)
        self.assertIsNotNone(truth.target, 'no /sim/place_target')
        xy0 = rospy.get_param('/ur5_sim/canister_xy')
        start = d['can_p'][0] if len(d['can_p']) else (np.nan,) * 3
        self.assertLess(
            float(np.hypot(start[0] - xy0[0], start[1] - xy0[1])),
            0.01,
            'canister did not start at the scene position %s but at %s (scene collides?)' % (xy0, list(start)),
        )
        verdict = judge.pick_and_place(d['can_t'], d['can_p'], truth.target)
        rospy.loginfo('pick-and-place verdict: %s', verdict)
        print('pick-and-place verdict: %s' % verdict)
        self.assertTrue(verdict.get('lifted_ok'), 'canister not lifted >= 5 cm for >= 2 s (ground truth): %s' % verdict)
        self.assertTrue(
            verdict.get('placed_ok'),
            'canister not placed standing within 3 cm of the target %s: %s' % (truth.target, verdict),
        )
        sr.check_limits_invariant(self, d)


def main():
    ap = argparse.ArgumentParser()
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument('--session', choices=['reference'])
    g.add_argument('--generate', type=int, metavar='SEED')
    ap.add_argument('--timeout', type=float, default=150.0, help='s, longest session playback')
    ap.add_argument('--settle', type=float, default=2.0, help='s of truth recorded after the session')
    PickAndPlace.args, _ = ap.parse_known_args(rospy.myargv()[1:])
    rospy.init_node('pick_and_place_test')
    import rostest

    rostest.rosrun('hand_teleop_system_tests', 'pick_and_place', PickAndPlace, sys.argv)


if __name__ == '__main__':
    main()
