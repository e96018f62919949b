"""The rotation helpers (no ROS) on 3x3 numpy rotation matrices: rotation vector <-> matrix,
quaternion (x, y, z, w, ROS order) <-> matrix, re-orthonormalisation and the angle between two
rotations. Frames are the caller's.

exp/log/renormalize run several times per control cycle: they work on Python floats (one
tolist() in, one array out), which is several times faster than numpy on 3x3 matrices. The
``*_rows`` variants take and return row tuples for callers that chain them without arrays."""

import math

import numpy as np


def exp(rv):
    """Rotation matrix of the rotation vector rv (axis * angle, rad), Rodrigues' formula."""
    return np.array(exp_rows(rv.tolist() if type(rv) is np.ndarray and rv.ndim == 1 else rv))


def exp_rows(rv):
    """exp() as a tuple of three row tuples (rv: any 3-sequence of numbers)."""
    x, y, z = float(rv[0]), float(rv[1]), float(rv[2])
    th2 = x * x + y * y + z * z
    if th2 < 1e-18:
        a, b = 1.0, 0.5
    else:
        th = math.sqrt(th2)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    # R = I + a K + b K^2 with K the cross-product matrix of rv; K^2 = rv rv^T - th2 I.
    return (
        (1.0 + b * (x * x - th2), b * x * y - a * z, b * x * z + a * y),
        (b * x * y + a * z, 1.0 + b * (y * y - th2), b * y * z - a * x),
        (b * x * z - a * y, b * y * z + a * x, 1.0 + b * (z * z - th2)),
    )


def log(R):
    """Rotation vector (rad) of a proper rotation matrix; angle in [0, pi]."""
    if type(R) is np.ndarray and R.shape == (3, 3):
        rows = R.tolist()
    else:
        rows = np.asarray(R, dtype=float).tolist()
    v = log_rows(rows)
    return np.array(v) if v is not None else _log_near_pi(np.array(rows, dtype=float))


def log_rows(R):
    """log() of a rotation given as three rows of floats, as a 3-tuple; None within 1e-4 rad of
    pi (log() handles that case)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    c = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    th = math.acos(c)
    vx, vy, vz = r21 - r12, r02 - r20, r10 - r01
    if th < 1e-6:
        return 0.5 * vx, 0.5 * vy, 0.5 * vz
    if math.pi - th > 1e-4:
        k = th / (2.0 * math.sin(th))
        return k * vx, k * vy, k * vz
    return None


def _log_near_pi(R):
    c = max(-1.0, min(1.0, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)))
    th = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    # Near pi: axis from the symmetric part (sin(th) ~ 0 makes v useless).
    B = 0.5 * (R + np.eye(3))
    k = int(np.argmax(np.diag(B)))
    axis = B[:, k] / math.sqrt(max(B[k, k], 1e-12))
    if np.dot(axis, v) < 0.0:
        axis = -axis
    return th * axis / np.linalg.norm(axis)


def angle_between(Ra, Rb):
    """Angle (rad) of the rotation taking Ra to Rb."""
    return float(np.linalg.norm(log(Ra.T @ Rb)))


def renormalize(R):
    """Cheap re-orthonormalisation of a rotation matrix that has drifted by round-off
    (Gram-Schmidt on the first two columns, third = cross product)."""
    rows = R.tolist() if type(R) is np.ndarray else np.asarray(R, dtype=float).tolist()
    return np.array(renormalize_rows(rows))


def renormalize_rows(R):
    """renormalize() on three rows of floats, returning three row tuples."""
    (a0, b0, _), (a1, b1, _), (a2, b2, _) = R
    k = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    a0, a1, a2 = a0 * k, a1 * k, a2 * k
    d = a0 * b0 + a1 * b1 + a2 * b2
    b0, b1, b2 = b0 - d * a0, b1 - d * a1, b2 - d * a2
    k = 1.0 / math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
    b0, b1, b2 = b0 * k, b1 * k, b2 * k
    return ((a0, b0, a1 * b2 - a2 * b1), (a1, b1, a2 * b0 - a0 * b2), (a2, b2, a0 * b1 - a1 * b0))


def matrix_from_quaternion(xyzw):
    """3x3 rotation matrix from a quaternion (x, y, z, w), normalised first (ROS message order)."""
    x, y, z, w = xyzw
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion_from_matrix(R):
    """Unit quaternion (x, y, z, w) of a 3x3 rotation matrix (Shepperd: the largest of w, x, y, z first)."""
    R = np.asarray(R, dtype=float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax([R[0, 0], R[1, 1], R[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return tuple(q)


def quaternion_angle(qa, qb):
    """Angle (rad, in [0, pi]) of the rotation between two quaternions (x, y, z, w), any norm."""
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    c = min(1.0, abs(float(np.dot(qa, qb))) / (np.linalg.norm(qa) * np.linalg.norm(qb)))
    return 2.0 * math.acos(c)
