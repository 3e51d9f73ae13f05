"""Planar rotations and headings, shared by the models, the planner and the robot glue.

Angles are yaws about the vertical [rad]; vectors are ground-plane (x, y) [m].
"""

import math

import numpy as np


def rot2(yaw) -> np.ndarray:
    """Planar rotation matrices for yaw angles of shape (...), shape (..., 2, 2)."""
    if isinstance(yaw, float):  # one angle: libm's cos and sin, which are numpy's
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s], [s, c]])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def rotate(yaw, v, cos_sin: tuple | None = None) -> np.ndarray:
    """Planar vectors ``v`` (..., 2) turned by ``yaw`` (broadcast) [rad]; ``cos_sin``
    is ``(np.cos(yaw), np.sin(yaw))`` where the caller has them."""
    v = np.asarray(v, dtype=float)
    if cos_sin is None and isinstance(yaw, float) and v.shape == (2,):
        # one angle, one vector: on floats (libm's cos and sin, which are numpy's)
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = v.tolist()
        return np.array([c * x - s * y, s * x + c * y])
    c, s = (np.cos(yaw), np.sin(yaw)) if cos_sin is None else cos_sin
    x, y = v[..., 0], v[..., 1]
    a, b = c * x - s * y, s * x + c * y
    out = np.empty(np.shape(a) + (2,))
    out[..., 0], out[..., 1] = a, b
    return out


def mean_yaw(yaws: np.ndarray) -> np.ndarray:
    """Circular mean of the last axis of ``yaws`` [rad]."""
    return np.arctan2(np.sin(yaws).sum(-1), np.cos(yaws).sum(-1))


def wrap(angle):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi
