"""Rotation matrices, quaternions (w, x, y, z) and URDF roll-pitch-yaw. Numpy only.

A URDF ``rpy`` is the extrinsic x-y-z sequence, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
"""

import math

import numpy as np


def rpy_to_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw to a rotation matrix: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = rpy
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) to a unit quaternion (w, x, y, z) with w >= 0."""
    R = np.asarray(R, dtype=float)
    t = float(np.trace(R))
    M = R.tolist()  # on floats: numpy's scalars round alike and cost more
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = np.array([0.25 * s, (M[2][1] - M[1][2]) / s, (M[0][2] - M[2][0]) / s,
                      (M[1][0] - M[0][1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * float(np.sqrt(1.0 + M[i][i] - M[j][j] - M[k][k]))
        q = np.empty(4)
        q[0] = (M[k][j] - M[j][k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (M[j][i] + M[i][j]) / s
        q[1 + k] = (M[k][i] + M[i][k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) to a rotation matrix (3, 3)."""
    # on floats: numpy's scalars round alike and cost more
    w, x, y, z = (np.asarray(q, dtype=float) / np.linalg.norm(q)).tolist()
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def rot_x(a: float) -> np.ndarray:
    """Rotation about x by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation about y by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation about z by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
