"""tool0 poses of the pick-and-place and the open 3F gripper's clearance to the canister (base_link, m)."""

import math

import numpy as np

from hand_teleop_sessions.scene import Scene


def pose(R, p) -> np.ndarray:
    """4x4 pose from a rotation and a position."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def rot_z(a) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def grasp_rotation(yaw: float) -> np.ndarray:
    """tool0 orientation in base_link for a level side grasp: z horizontal at `yaw`, y up,
    x = y cross z (horizontal), so the 3F fingers (closing along tool0 x) close horizontally."""
    z = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    y = np.array([0.0, 0.0, 1.0])
    x = np.cross(y, z)
    return np.column_stack((x, y, z))


# Envelope of the open 3F in tool0 [m], from the finger links in the ur5_sim world (their
# world-aligned boxes reach 0.235 m along z and +-0.12 m along x; the links themselves ~0.22 and
# +-0.10): fingertips up to 0.22 m out along z, +-0.10 m along x, +-0.08 m along y
GRIPPER_ENVELOPE = np.array(
    [
        [x, y, z]
        for x in (-0.10, -0.05, 0.0, 0.05, 0.10)
        for y in (-0.08, 0.0, 0.08)
        for z in (0.0, 0.055, 0.11, 0.165, 0.22)
    ]
)


def gripper_clearance(T, scene: Scene) -> float:
    """Smallest horizontal distance [m] from the open gripper's envelope (points below the
    canister top + 1 cm) to the canister surface; +inf if no point is that low."""
    pts = (T[:3, :3] @ GRIPPER_ENVELOPE.T).T + T[:3, 3]
    low = pts[:, 2] < scene.table_top_z + scene.canister_height + 0.01
    if not low.any():
        return float('inf')
    d = np.linalg.norm(pts[low, :2] - np.asarray(scene.canister_xy), axis=1) - scene.canister_radius
    return float(d.min())


def path_clear(R, waypoints, scene: Scene, margin: float = 0.015, steps: int = 25) -> bool:
    """True if tool0 moving along the polyline `waypoints` with orientation R keeps the open
    gripper `margin` m away from the canister."""
    for a, b in zip(waypoints, waypoints[1:]):
        for s in np.linspace(0.0, 1.0, steps):
            if gripper_clearance(pose(R, a + s * (b - a)), scene) < margin:
                return False
    return True
