"""Declared parameters of the cell scene (config/scene.yaml: table, initial joints, canister, place
target), validated with hand_teleop_common.params; read by the URDF generator, the simulator and the
session planner."""

import math

from hand_teleop_common.params import Param
from hand_teleop_kinematics import ur5_model

SCENE_PARAMS = (
    Param(
        'table_height',
        float,
        0.75,
        'm',
        'table top above the floor (robot base_link is bolted to it)',
        min=0.3,
        max=1.5,
    ),
    Param('q0', list, list(ur5_model.Q0), 'rad', 'initial joints shoulder_pan..wrist_3', length=6),
    Param('canister_xy', list, [0.60, 0.25], 'm', 'canister centre (x, y) in base_link', length=2),
    Param('canister_yaw', float, 0.0, 'rad', 'canister rotation about z', min=-math.pi, max=math.pi),
    Param('canister_radius', float, 0.033, 'm', 'canister radius', min=0.01, max=0.1),
    Param('canister_height', float, 0.115, 'm', 'canister height', min=0.02, max=0.4),
    Param('canister_mass', float, 0.02, 'kg', 'canister mass (empty aluminium can)', min=0.001, max=2.0),
    Param('canister_friction', float, 0.8, '', 'canister Coulomb friction coefficient', min=0.05, max=3.0),
    Param(
        'place_target_xyz',
        list,
        [0.50, -0.20, 0.0575],
        'm',
        'where the canister should be put down (centre, base_link)',
        length=3,
    ),
)
