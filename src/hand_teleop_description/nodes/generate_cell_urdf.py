#!/usr/bin/env python3
"""Print the cell URDF for a scene file; description.launch sets robot_description from it
(`param command=`) before robot_state_publisher starts, with or without a simulator.

generate_cell_urdf.py [--simulator-parts true|false] [scene.yaml]
  --simulator-parts true: the exact model pybullet loads (with its <contact> friction blocks and
                    placeholder masses); default false: the robot_description model without them.
"""

import argparse
import sys

from hand_teleop_common.params import ParamError, load_yaml, validate
from hand_teleop_description.scene_params import SCENE_PARAMS
from hand_teleop_description.urdf_gen import cell_urdf


def main(argv):
    ap = argparse.ArgumentParser(prog='generate_cell_urdf.py')
    ap.add_argument('--simulator-parts', type=str.lower, choices=('true', 'false', '1', '0'), default='false')
    ap.add_argument('scene', nargs='?')
    args = ap.parse_args(argv[1:])
    raw = load_yaml(args.scene) if args.scene else {}
    try:
        p = validate(SCENE_PARAMS, raw)
    except ParamError as e:
        sys.stderr.write('generate_cell_urdf: %s\n' % e)
        return 1
    sys.stdout.write(cell_urdf(table_height=p.table_height, simulator_parts=args.simulator_parts in ('true', '1')))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
