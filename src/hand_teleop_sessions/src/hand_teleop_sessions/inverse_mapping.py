"""The inverse of the control nodes' hand mapping (hand_mapping.HandMapping: v_base = M v_unity,
positions times `scale`): the palm motion in Unity that the nodes turn into a given base_link motion."""

import numpy as np

from hand_teleop_control.hand_mapping import HandMapping


def unity_delta_from_base(mapping: HandMapping, d_base) -> np.ndarray:
    """Palm displacement in Unity that the mapping turns into the base_link displacement d_base
    (inverse of hand_mapping: d_base = scale * M d_unity, M orthonormal)."""
    M = np.asarray(mapping.unity_to_base, dtype=float)
    return M.T @ (np.asarray(d_base, dtype=float) / mapping.scale)


def unity_rotation_from_base(mapping: HandMapping, R_base) -> np.ndarray:
    """Numeric Unity rotation that the mapping turns into the base_link rotation R_base
    (palm vectors v_u rotate as M^T R_base M v_u; a proper rotation for det(M) = +-1)."""
    M = np.asarray(mapping.unity_to_base, dtype=float)
    return M.T @ np.asarray(R_base, dtype=float) @ M
