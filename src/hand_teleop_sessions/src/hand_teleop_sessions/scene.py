"""The robot cell as the session planner sees it (base_link, m): canister, table top, place target
and the initial joints Q0, read from the cell's scene file with its declared parameters
(hand_teleop_description.scene_params, the same the simulator and the URDF generator validate)."""

from dataclasses import dataclass
from typing import Tuple

from hand_teleop_common.params import load_yaml, validate
from hand_teleop_description.scene_params import SCENE_PARAMS

_DECLARED = validate(SCENE_PARAMS)  # the declared defaults (config/scene.yaml ships the same)


@dataclass
class Scene:
    """The robot cell, all in base_link [m] unless stated."""

    canister_xy: Tuple[float, float] = tuple(_DECLARED.canister_xy)  # canister axis
    canister_radius: float = _DECLARED.canister_radius
    canister_height: float = _DECLARED.canister_height
    table_top_z: float = 0.0  # table top height in base_link (the robot is bolted to it)
    place_xy: Tuple[float, float] = tuple(_DECLARED.place_target_xyz[:2])  # where the canister axis must end
    q0: Tuple[float, ...] = tuple(_DECLARED.q0)  # rad


def scene_from_dict(d: dict) -> Scene:
    """Scene from scene.yaml content (src/hand_teleop_description/config/scene.yaml), validated
    against SCENE_PARAMS (ParamError, a ValueError, names a bad or unknown key). Positions are in
    base_link with the robot bolted to the table top, so the table top is base_link z = 0;
    `table_height` is the table above the floor and does not move base_link."""
    p = validate(SCENE_PARAMS, d)
    return Scene(
        canister_xy=tuple(float(x) for x in p.canister_xy),
        canister_radius=float(p.canister_radius),
        canister_height=float(p.canister_height),
        place_xy=tuple(float(x) for x in p.place_target_xyz[:2]),
        q0=tuple(float(x) for x in p.q0),
    )


def load_scene(path) -> Scene:
    return scene_from_dict(load_yaml(str(path)))
