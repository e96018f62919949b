"""UR5 (CB3) model facts used by the simulator: joint names, limits, DH parameters, forward
kinematics in the controller's Base frame, and rotation-vector helpers (pure numpy, no ROS).

Frames: `base_link` is REP-103 aligned (X forward, Z up); the controller's `base` frame (in which
tool_vector_actual / CartesianInfo are expressed) is base_link rotated pi about Z. With an
all-zero TCP offset the TCP is the flange (`tool0`).
"""
import math

import numpy as np

from hand_teleop_kinematics import so3

JOINT_NAMES = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
               'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint')

# Standard DH (urcontrol.conf via ur_description): a [m], d [m], alpha [rad].
DH_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
DH_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)

# Joint limits (ur_description): position [rad] (elbow +-pi, others +-2pi), speed [rad/s]
# (noetic yaml: pi rad/s on every joint, from the CB3 manual), effort [N m].
POSITION_LOWER = (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi)
POSITION_UPPER = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
SPEED_LIMIT = (math.pi,) * 6
EFFORT_LIMIT = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)

# Link masses [kg] (ur_description, both branches).
LINK_MASSES = {'base_link': 4.0, 'shoulder_link': 3.7, 'upper_arm_link': 8.393,
               'forearm_link': 2.275, 'wrist_1_link': 1.219, 'wrist_2_link': 1.219,
               'wrist_3_link': 0.1879}

# The authors' initial joint configuration (rad).
Q0 = (-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324)

# base_link -> base (controller Base): rotation pi about z.
R_BASELINK_BASE = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])


def dh_forward(q):
    """4x4 transform controller Base -> flange (tool0) for joint angles q (rad), standard DH."""
    T = np.eye(4)
    for i in range(6):
        ct, st = math.cos(q[i]), math.sin(q[i])
        ca, sa = math.cos(DH_ALPHA[i]), math.sin(DH_ALPHA[i])
        A = np.array([[ct, -st * ca, st * sa, DH_A[i] * ct],
                      [st, ct * ca, -ct * sa, DH_A[i] * st],
                      [0.0, sa, ca, DH_D[i]],
                      [0.0, 0.0, 0.0, 1.0]])
        T = T @ A
    return T


def rotvec_from_matrix(R):
    """Axis-angle rotation vector (rad) of a 3x3 rotation matrix, angle in [0, pi]."""
    R = np.asarray(R, dtype=float)
    cos_a = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    angle = math.acos(cos_a)
    if angle < 1e-9:
        return np.zeros(3)
    if math.pi - angle < 1e-6:
        # Near pi: axis from the diagonal of (R + I) / 2 = n n^T.
        M = (R + np.eye(3)) / 2.0
        k = int(np.argmax(np.diag(M)))
        n = M[:, k] / math.sqrt(max(M[k, k], 1e-12))
        return n / np.linalg.norm(n) * angle
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / (2.0 * math.sin(angle)) * angle


matrix_from_quaternion = so3.matrix_from_quaternion  # 3x3 rotation from (x, y, z, w)


def tool_vector(T_base_tool):
    """[x, y, z, rx, ry, rz] (m, rad rotation vector) from a 4x4 Base->TCP transform."""
    return np.concatenate([T_base_tool[:3, 3], rotvec_from_matrix(T_base_tool[:3, :3])])


__all__ = ['JOINT_NAMES', 'DH_A', 'DH_D', 'DH_ALPHA', 'POSITION_LOWER', 'POSITION_UPPER',
           'SPEED_LIMIT', 'EFFORT_LIMIT', 'LINK_MASSES', 'Q0', 'R_BASELINK_BASE', 'dh_forward',
           'rotvec_from_matrix', 'matrix_from_quaternion', 'tool_vector']
