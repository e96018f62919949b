#!/usr/bin/env python3
"""Analyse a RECORDED run bag (the live graph while a hand session played): print the outcome
table and write the report folder (outcome.json, PNG plots, camera montage + GIF).

    analyze_session.py BAG --out DIR [--scene FILE] [--config-dir DIR] [--place X Y]
                       [--no-plots] [--no-cameras]

Topics read: /leap_motion_input, /system_mode, /joint_states, /joint_speed, /joint_speed_temp,
/SModelRobotOutput, /SModelRobotInput, /sim/canister_pose, /sim/tcp_pose, */status,
/camera{1,2,3}/image/compressed (any may be missing; what needs it is reported n/a).
The hand mapping, arm hand and limits come from the control nodes' YAMLs (--config-dir,
default hand_teleop_control/config), the place target from --place, else the recorded
/sim/place_target, else the scene (default hand_teleop_description/config/scene.yaml).
Exit status: 0 = pick-and-place succeeded (lifted >= 5 cm for >= 2 s, then placed within 3 cm)
within the limits, 1 = it did not succeed, 2 = the bag could not be read, 3 = it succeeded but the
limits row failed (a command over qd_max / a_max from command to command, or measured acceleration
over the tolerance; the table's 'limits' row says which).
"""

import argparse
import json
import os
import sys

from hand_teleop_common.paths import package_dir
from hand_teleop_common.vocabulary import REACHING
from hand_teleop_control import control_params
from hand_teleop_control.hand_mapping import HandMapping
from hand_teleop_sessions import run_analysis as ra
from hand_teleop_sessions.scene import load_scene

DEFAULT_SCENE = str(package_dir('hand_teleop_description') / 'config' / 'scene.yaml')
DEFAULT_CONFIG = str(package_dir('hand_teleop_control') / 'config')


def run_config(config_dir, scene_path=None, place=None) -> ra.RunConfig:
    r = control_params.arm_yaml(REACHING, config_dir)  # arm.yaml + reaching.yaml
    cfg = ra.RunConfig()
    if 'unity_to_base' in r:
        cfg.mapping = HandMapping.from_params(r['unity_to_base'], float(r.get('motion_scale', 1.0)))
    cfg.arm_hand = r.get('hand', cfg.arm_hand)
    cfg.c1 = float(r.get('c1', cfg.c1))
    cfg.c1_release = float(r.get('c1_release', cfg.c1_release))
    cfg.max_frame_interval = float(r.get('max_frame_interval', cfg.max_frame_interval))
    if 'qd_max' in r:
        cfg.qd_max = tuple(float(x) for x in r['qd_max'])
    if 'a_max' in r:
        cfg.a_max = tuple(float(x) for x in r['a_max'])
    if scene_path and os.path.isfile(scene_path):
        sc = load_scene(scene_path)
        cfg.place_xy, cfg.canister_xy, cfg.table_top_z = sc.place_xy, sc.canister_xy, sc.table_top_z
    if place:
        cfg.place_xy = tuple(place)
    return cfg


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('bag')
    ap.add_argument('--out', required=True, help='report folder (created)')
    ap.add_argument('--scene', default=DEFAULT_SCENE, help='scene YAML (place target)')
    ap.add_argument('--config-dir', default=DEFAULT_CONFIG, help='control node YAMLs')
    ap.add_argument('--place', nargs=2, type=float, metavar=('X', 'Y'), help='place target, base_link m')
    ap.add_argument('--no-plots', action='store_true')
    ap.add_argument('--no-cameras', action='store_true')
    a = ap.parse_args(argv)
    cfg = run_config(a.config_dir, a.scene, a.place)
    try:
        data = ra.load_run(a.bag)
    except Exception as e:
        print(f'analyze_session: cannot read {a.bag}: {e}', file=sys.stderr)
        return 2
    if not a.place and data.place_xy is not None:
        cfg.place_xy = data.place_xy  # the simulator's own target beats the scene file
    o = ra.analyze(data, cfg)
    os.makedirs(a.out, exist_ok=True)
    notes = []
    if not a.no_plots:
        from hand_teleop_sessions import run_report

        notes = run_report.write_report(a.bag, data, o, cfg, a.out, cameras=not a.no_cameras)
    summary = ra.summary_json(o)
    summary['report_files'] = o.get('report_files', [])
    summary['notes'] = notes
    with open(os.path.join(a.out, 'outcome.json'), 'w') as f:
        json.dump(summary, f, indent=2)
    table = ra.outcome_table(o)
    with open(os.path.join(a.out, 'outcome.txt'), 'w') as f:
        f.write(table + '\n')
    print(table)
    for n in notes:
        print(f'note: {n}')
    print(f'report: {a.out}')
    if not o['success']:
        return 1
    if not o['limits'].get('ok'):
        print(f"analyze_session: LIMITS FAILED: {ra.limits_line(o['limits'])}", file=sys.stderr)
        return 3
    return 0


if __name__ == '__main__':
    sys.exit(main())
