#!/usr/bin/env python3
"""Print the cell URDF for a scene file (used by sim.launch to set robot_description before
robot_state_publisher starts): generate_cell_urdf.py [scene.yaml]."""
import sys

from hand_teleop_control.params import ParamError, load_yaml, validate
from ur5_sim.sim_params import SCENE_PARAMS
from ur5_sim.urdf_gen import cell_urdf


def main(argv):
    raw = load_yaml(argv[1]) if len(argv) > 1 else {}
    try:
        p = validate(SCENE_PARAMS, raw)
    except ParamError as e:
        sys.stderr.write('generate_cell_urdf: %s\n' % e)
        return 1
    sys.stdout.write(cell_urdf(table_height=p.table_height))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
