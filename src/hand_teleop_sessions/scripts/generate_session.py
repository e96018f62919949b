#!/usr/bin/env python3
"""Generate a hand session bag (what `rosbag record /leap_motion_input /system_mode` of a live
Unity session holds) for the canister pick-and-place in a scene, without a running ROS.

    generate_session.py --seed N --scene FILE --out BAG [--mapping YAML] [--canister X Y]
                        [--place X Y] [--arm-hand left|right] [--gesture-hand left|right]
                        [--compression bz2|lz4|none] [--start-time S] [--force]

The plan is checked before writing (ideal replay through Algorithms 1-3 reaches the grasp, IK
exists along the path, the gesture classifier selects the recorded modes); a failing plan is
refused unless --force. The reference session of the repository is regenerated with
(see session_bag's docstring):

    source scripts/env.sh && src/hand_teleop_sessions/scripts/generate_session.py --seed 1 \
        --scene src/hand_teleop_description/config/scene.yaml \
        --out src/hand_teleop_sessions/sessions/reference_session.bag --overwrite
"""

import argparse
import os
import sys

from hand_teleop_common.paths import package_dir
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_control import control_params
from hand_teleop_control.hand_mapping import HandMapping
from hand_teleop_sessions import session_bag
from hand_teleop_sessions.plan import plan_session
from hand_teleop_sessions.plan_params import PlanParams
from hand_teleop_sessions.scene import Scene, load_scene
from hand_teleop_sessions.verify import verify

DEFAULT_START = 1565000000.0  # s, fixed session start stamp (bags are reproducible byte for byte)


def find_key(d, key):
    """First value of `key` anywhere in a nested dict (node YAMLs may nest their params)."""
    if isinstance(d, dict):
        if key in d:
            return d[key]
        for v in d.values():
            r = find_key(v, key)
            if r is not None:
                return r
    return None


def load_mapping(path):
    import yaml

    with open(path) as f:
        d = yaml.safe_load(f) or {}
    m = find_key(d, 'unity_to_base')
    s = find_key(d, 'scale')
    if s is None:
        s = find_key(d, 'motion_scale')
    if m is None:
        raise SystemExit(f'{path}: no unity_to_base parameter')
    return HandMapping.from_params(m, 1.0 if s is None else float(s))


def control_defaults(config_dir):
    """(mapping, arm hand, gesture hand) from the control nodes' YAMLs, where present."""
    import yaml

    out = [HandMapping(), PlanParams.arm_hand, PlanParams.gesture_hand]
    g = os.path.join(config_dir, 'gesture_mode.yaml')
    d = control_params.arm_yaml(REACHING, config_dir)  # arm.yaml + reaching.yaml, where present
    if d:
        if 'unity_to_base' in d:
            out[0] = HandMapping.from_params(d['unity_to_base'], float(d.get('motion_scale', 1.0)))
        out[1] = d.get('hand', out[1])
    if os.path.isfile(g):
        with open(g) as f:
            out[2] = (yaml.safe_load(f) or {}).get('hand', out[2])
    return tuple(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seed', type=int, required=True, help='random seed (int)')
    ap.add_argument('--scene', help='scene YAML of the simulator (default: built-in scene)')
    ap.add_argument('--out', required=True, help='output .bag')
    ap.add_argument(
        '--mapping',
        help='YAML with unity_to_base (9 floats) and scale/motion_scale '
        '(default: the control nodes\' config/arm.yaml + reaching.yaml)',
    )
    ap.add_argument(
        '--config-dir',
        default=str(package_dir('hand_teleop_control') / 'config'),
        help='control node YAMLs: hand mapping, arm hand, gesture hand',
    )
    ap.add_argument(
        '--canister', nargs=2, type=float, metavar=('X', 'Y'), help='override the canister position, base_link m'
    )
    ap.add_argument('--place', nargs=2, type=float, metavar=('X', 'Y'), help='override the place target, base_link m')
    ap.add_argument('--arm-hand', choices=('left', 'right'), help='default: arm.yaml / reaching.yaml hand')
    ap.add_argument('--gesture-hand', choices=('left', 'right'), help='default: gesture_mode.yaml hand')
    ap.add_argument('--compression', choices=('bz2', 'lz4', 'none'), default='bz2')
    ap.add_argument('--start-time', type=float, default=DEFAULT_START, help='session start stamp, s')
    ap.add_argument('--callerid', default=session_bag.DEFAULT_CALLERID)
    ap.add_argument('--overwrite', action='store_true', help='replace an existing bag')
    ap.add_argument('--force', action='store_true', help='write even if the plan check fails')
    a = ap.parse_args(argv)

    scene = load_scene(a.scene) if a.scene else Scene()
    if a.canister:
        scene.canister_xy = tuple(a.canister)
    if a.place:
        scene.place_xy = tuple(a.place)
    mapping, arm_hand, gesture_hand = control_defaults(a.config_dir)
    if a.mapping:
        mapping = load_mapping(a.mapping)
    params = PlanParams(arm_hand=a.arm_hand or arm_hand, gesture_hand=a.gesture_hand or gesture_hand)
    session = plan_session(scene, a.seed, mapping, params)
    problems = verify(session)
    for p in problems:
        print(f'plan check: {p}', file=sys.stderr)
    if problems and not a.force:
        print('refusing to write a session that would not do the pick-and-place (use --force)', file=sys.stderr)
        return 1
    if os.path.exists(a.out) and not a.overwrite:
        print(f'{a.out} exists (use --overwrite)', file=sys.stderr)
        return 1
    session_bag.write_session(
        a.out,
        session,
        int(round(a.start_time * 1e9)),
        compression=None if a.compression == 'none' else a.compression,
        callerid=a.callerid,
        overwrite=a.overwrite,
    )
    arm = session.arm()
    drops = sum(1 for i in range(1, len(arm)) if arm[i - 1].is_present and not arm[i].is_present)
    print(
        f'{a.out}: {len(session.frames)} frames, {session.duration:.1f} s, '
        f'{len(session.mode_events)} mode events, {drops} drop-outs, '
        f'canister {scene.canister_xy}, place {scene.place_xy}, {os.path.getsize(a.out) / 1024:.0f} KiB'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
