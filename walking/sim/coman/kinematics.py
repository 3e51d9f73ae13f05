"""Analytic forward and inverse kinematics of one COMAN leg in the waist frame.

The chain from the waist is HipSag (y) -> HipLat (x) -> HipYaw (z) -> KneeSag (y)
-> AnkLat (x) -> AnkSag (y). COMAN's three hip axes meet at the hip centre and its
two ankle axes at the ankle centre, and the thigh and shank are straight along the
link z axes, so the inverse kinematics is exact in closed form:

1. the hip-ankle distance gives the knee;
2. the hip seen from the foot frame gives the ankle roll, then the ankle pitch;
3. the hip rotation ``Ry(q1) Rx(q2) Rz(q3)`` follows from the foot rotation and
   is split into its y-x-z angles.

Every length is read from the joint offsets of ``joints.csv``; :func:`leg_geometry`
checks the offsets have the structure the closed form needs (no small x/y parts)
and raises ModelDefinitionError otherwise. Numpy only.
"""

import math
import warnings
from dataclasses import dataclass
from functools import cache
from typing import NamedTuple

import numpy as np

from walking.exceptions import ModelDefinitionError
from walking.sim.coman.constants import FEET, FOOT_BODIES, LEG_JOINTS
from walking.sim.coman.figures import joint_by_child, joint_table, rot_x, rot_y, rot_z

_SIDE_PREFIX = {"left": "l", "right": "r"}
_EXPECTED_AXES = ((0, 1, 0), (1, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 0))
_TOL = 1e-12


class JointLimitWarning(UserWarning):
    """Leg IK clipped a joint to its limit or the target was out of reach."""


@dataclass(frozen=True)
class LegGeometry:
    """One leg's figures from ``joints.csv``, in the waist frame.

    Attributes:
        side: ``"left"`` or ``"right"``.
        hip: Hip joint centre (where the hip axes meet), (3,) [m].
        thigh: Hip centre to knee axis [m].
        shank: Knee axis to ankle centre [m].
        ankle_to_sole: Ankle centre to the sole frame, straight down the foot [m].
        ankle_to_ft: Ankle centre to the ankle F/T frame (sole plate) [m].
        lower: Lower joint limits (6,) [rad], chain order.
        upper: Upper joint limits (6,) [rad], chain order.
    """

    side: str
    hip: np.ndarray
    thigh: float
    shank: float
    ankle_to_sole: float
    ankle_to_ft: float
    lower: np.ndarray
    upper: np.ndarray


class LegSolution(NamedTuple):
    """Result of :func:`solve_leg`.

    Attributes:
        q: Joint angles (6,) [rad] in chain order, within the limits.
        clipped: Whether a joint was clipped to its limit.
        reachable: Whether the hip-ankle distance was within the leg's reach
            (if not, the knee was clipped and the ankle falls short).
    """

    q: np.ndarray
    clipped: bool
    reachable: bool


def _check_side(side: str) -> None:
    if side not in FEET:
        raise ValueError(f"side must be one of {FEET}, got {side!r}")


@cache
def leg_geometry(side: str) -> LegGeometry:
    """Figures of one leg, checked for the structure the closed-form IK needs."""
    _check_side(side)
    table = joint_table()
    rows = [table[name] for name in LEG_JOINTS[side]]
    for row, axis in zip(rows, _EXPECTED_AXES, strict=True):
        if row.axis != tuple(float(a) for a in axis) or any(row.rpy):
            raise ModelDefinitionError(
                f"{row.name}: the leg IK assumes axis {axis} and rpy 0, got "
                f"{row.axis} and {row.rpy}"
            )
    hip_sag, hip_lat, hip_yaw, knee, ank_lat, ank_sag = (np.array(r.pos) for r in rows)
    # Spherical hip: HipLat on the HipSag axis (y), HipYaw's offset along its own axis.
    # Straight links: knee and ankle offsets along -z; the ankle axes meet.
    if (abs(hip_lat[0]) > _TOL or abs(hip_lat[2]) > _TOL
            or np.abs(hip_yaw[:2]).max() > _TOL or np.abs(knee[:2]).max() > _TOL
            or np.abs(ank_lat[:2]).max() > _TOL or np.abs(ank_sag).max() > _TOL):
        raise ModelDefinitionError(
            f"{side} leg offsets have x/y parts the closed-form IK does not model"
        )
    p = _SIDE_PREFIX[side]
    foot = FOOT_BODIES[side]
    sole = table[f"{p}_sole_joint"]
    ft = table[f"{p}_leg_ft_joint"]
    for row in (sole, ft):
        if row.parent != foot or abs(row.pos[0]) > _TOL or abs(row.pos[1]) > _TOL:
            raise ModelDefinitionError(f"{row.name} is not straight below the ankle")
    if joint_by_child(foot).name != LEG_JOINTS[side][-1]:
        raise ModelDefinitionError(f"{foot} is not the child of {LEG_JOINTS[side][-1]}")
    return LegGeometry(
        side=side,
        hip=hip_sag + hip_lat,
        thigh=float(-(hip_yaw[2] + knee[2])),
        shank=float(-ank_lat[2]),
        ankle_to_sole=float(-sole.pos[2]),
        ankle_to_ft=float(-ft.pos[2]),
        lower=np.array([r.lower for r in rows]),
        upper=np.array([r.upper for r in rows]),
    )


def leg_fk(side: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ankle centre (3,) [m] and foot rotation (3, 3) in the waist frame.

    Args:
        side: ``"left"`` or ``"right"``.
        q: Joint angles (6,) [rad] in chain order (``LEG_JOINTS[side]``).
    """
    g = leg_geometry(side)
    q1, q2, q3, q4, q5, q6 = np.asarray(q, dtype=float)
    R_hip = rot_y(q1) @ rot_x(q2) @ rot_z(q3)
    R_shank = R_hip @ rot_y(q4)
    ankle = g.hip + R_hip @ np.array([0.0, 0.0, -g.thigh]) + R_shank @ np.array(
        [0.0, 0.0, -g.shank])
    return ankle, R_shank @ rot_x(q5) @ rot_y(q6)


def sole_to_ankle(side: str, sole_position: np.ndarray,
                  foot_rotation: np.ndarray | None = None) -> np.ndarray:
    """Ankle centre (3,) for a sole frame at ``sole_position`` (default: foot flat)."""
    g = leg_geometry(side)
    R = np.eye(3) if foot_rotation is None else np.asarray(foot_rotation, dtype=float)
    up = np.array([0.0, 0.0, g.ankle_to_sole])
    return np.asarray(sole_position, dtype=float) + R @ up


def solve_leg(side: str, ankle_position: np.ndarray, foot_yaw: float = 0.0, *,
              foot_rotation: np.ndarray | None = None) -> LegSolution:
    """Closed-form leg IK: joint angles putting the ankle at a pose in the waist frame.

    Args:
        side: ``"left"`` or ``"right"``.
        ankle_position: Ankle centre (3,) in the waist frame [m].
        foot_yaw: Foot yaw relative to the waist [rad]; the foot is kept flat
            (parallel to the waist's x-y plane).
        foot_rotation: Full foot rotation (3, 3) in the waist frame, overriding
            ``foot_yaw`` (e.g. to keep the foot level under a tilted waist).

    Returns:
        The angles in chain order, clipped to the limits, with flags.
    """
    g = leg_geometry(side)
    R_f = rot_z(foot_yaw) if foot_rotation is None else np.asarray(foot_rotation, float)
    # The hip seen from the foot frame.
    r = R_f.T @ (g.hip - np.asarray(ankle_position, dtype=float))
    t, s = g.thigh, g.shank
    cos_knee = (r @ r - t * t - s * s) / (2.0 * t * s)
    reachable = bool(-1.0 <= cos_knee <= 1.0)
    q4 = math.acos(min(max(cos_knee, -1.0), 1.0))
    vx, vz = -t * math.sin(q4), s + t * math.cos(q4)  # hip in the shank frame (y = 0)
    sin_roll = r[1] / vz
    reachable = bool(reachable and abs(sin_roll) <= 1.0)
    q5 = math.asin(min(max(sin_roll, -1.0), 1.0))
    q6 = math.atan2(vx, vz * math.cos(q5)) - math.atan2(r[0], r[2])
    R_hip = R_f @ rot_y(-q6) @ rot_x(-q5) @ rot_y(-q4)
    q2 = math.asin(min(max(-R_hip[1, 2], -1.0), 1.0))
    q3 = math.atan2(R_hip[1, 0], R_hip[1, 1])
    q1 = math.atan2(R_hip[0, 2], R_hip[2, 2])
    q = np.array([q1, q2, q3, q4, q5, q6])
    q = (q + np.pi) % (2.0 * np.pi) - np.pi
    q_clipped = np.clip(q, g.lower, g.upper)
    return LegSolution(q_clipped, bool(np.any(q_clipped != q)), reachable)


def leg_ik(side: str, ankle_position: np.ndarray, foot_yaw: float = 0.0, *,
           foot_rotation: np.ndarray | None = None, warn: bool = True) -> np.ndarray:
    """Joint angles (6,) [rad] in chain order for an ankle pose in the waist frame.

    Same as :func:`solve_leg`, returning the angles only; a clipped joint or an
    unreachable target emits a :class:`JointLimitWarning` unless ``warn`` is False.
    """
    sol = solve_leg(side, ankle_position, foot_yaw, foot_rotation=foot_rotation)
    if warn and (sol.clipped or not sol.reachable):
        what = "joint clipped to its limit" if sol.reachable else "target out of reach"
        warnings.warn(f"{side} leg IK: {what}", JointLimitWarning, stacklevel=2)
    return sol.q
