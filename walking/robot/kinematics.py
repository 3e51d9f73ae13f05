"""Closed-form forward and inverse kinematics of a robot's legs, in the waist frame.

Each leg's chain from the waist (``legs.<side>.joints`` of the description) is hip
pitch (y) -> hip roll (x) -> hip yaw (z) -> knee (y) -> ankle roll (x) -> ankle
pitch (y). When the three hip axes meet at the hip centre, the two ankle axes at
the ankle centre, and the thigh and shank are straight along the link z axes, the
inverse kinematics is exact in closed form:

1. the hip-ankle distance gives the knee;
2. the hip seen from the foot frame gives the ankle roll, then the ankle pitch;
3. the hip rotation ``Ry(q1) Rx(q2) Rz(q3)`` follows from the foot rotation and
   is split into its y-x-z angles.

Every length and axis is read from the description's joints table;
:func:`leg_geometry` checks the chain has the structure the closed form needs
(each axis along its expected one, either way round; no rpy; no small x/y parts
in the offsets; soles and F/T frames straight below the ankle) and raises
ModelDefinitionError otherwise. A joint whose axis points the other way round
(e.g. a knee about -y) has its angle's sign flipped. :class:`RobotKinematics`
holds what the numpy glue needs of a description: both legs, the joint vector's
layout, the F/T and IMU mounting. Numpy only.
"""

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from walking.exceptions import ModelDefinitionError
from walking.robot.description import LEG_CHAIN, LegDescription, RobotDescription
from walking.robot.rotations import rot_x, rot_y, rot_z

_EXPECTED_AXES = ((0, 1, 0), (1, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 0))
_TOL = 1e-12


class JointLimitWarning(UserWarning):
    """Leg IK clipped a joint to its limit or the target was out of reach."""


@dataclass(frozen=True)
class LegGeometry:
    """One leg's figures from the description, in the waist frame.

    Attributes:
        side: ``"left"`` or ``"right"``.
        joints: The chain's joint names (hip pitch ... ankle pitch).
        indices: Their positions in the joint vector (actuator order), (6,).
        signs: +1 or -1 per joint: -1 where the axis points the other way round
            from the closed form's.
        hip: Hip joint centre (where the hip axes meet), (3,) [m].
        thigh: Hip centre to knee axis [m].
        shank: Knee axis to ankle centre [m].
        ankle_to_sole: Ankle centre to the sole frame, straight down the foot [m].
        ankle_to_ft: Ankle centre to the ankle F/T frame (sole plate) [m].
        lower: Lower joint limits (6,) [rad], chain order.
        upper: Upper joint limits (6,) [rad], chain order.
        sole_centre: Centre of the sole box in the foot frame, (3,) [m].
        sole_half: Half sizes of the sole box, (3,) [m].
    """

    side: str
    joints: tuple[str, ...]
    indices: np.ndarray
    signs: np.ndarray
    hip: np.ndarray
    thigh: float
    shank: float
    ankle_to_sole: float
    ankle_to_ft: float
    lower: np.ndarray
    upper: np.ndarray
    sole_centre: np.ndarray
    sole_half: np.ndarray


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


def sole_box(description: RobotDescription, leg: LegDescription
             ) -> tuple[np.ndarray, np.ndarray]:
    """Centre (3,) in the foot frame and half sizes (3,) of one sole box [m].

    The footprint spans the four foot-corner frames (relative to the sole frame);
    the box's bottom face lies on the sole frame.
    """
    sole_row = description.joint_by_child(leg.sole_frame)
    rows = [description.joint_by_child(c) for c in leg.sole_corners]
    for row in rows:
        if row.parent != leg.sole_frame:
            raise ModelDefinitionError(
                f"{row.name}: the sole corner {row.child!r} must be placed relative to the "
                f"sole frame {leg.sole_frame!r}, not {row.parent!r}")
    sole = np.array(sole_row.pos)
    corners = np.array([row.pos for row in rows])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    thickness = description.sole_half_thickness
    centre = sole + np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, thickness])
    half = np.array([(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, thickness])
    return centre, half


def leg_geometry(description: RobotDescription, leg: LegDescription) -> LegGeometry:
    """Figures of one leg, checked for the structure the closed-form IK needs."""
    table = description.joints
    rows = [table[name] for name in leg.joints]
    signs = []
    for row, axis, what in zip(rows, _EXPECTED_AXES, LEG_CHAIN, strict=True):
        expected = tuple(float(a) for a in axis)
        if row.axis == expected and not any(row.rpy):
            signs.append(1.0)
        elif row.axis == tuple(-a for a in expected) and not any(row.rpy):
            signs.append(-1.0)
        else:
            raise ModelDefinitionError(
                f"{row.name} ({leg.side} {what}): the leg IK assumes axis {axis} (or its "
                f"opposite) and rpy 0, got {row.axis} and {row.rpy}"
            )
    hip_sag, hip_lat, hip_yaw, knee, ank_lat, ank_sag = (np.array(r.pos) for r in rows)
    # Spherical hip: hip roll on the hip pitch axis (y), hip yaw's offset along its own
    # axis. Straight links: knee and ankle offsets along -z; the ankle axes meet.
    if (abs(hip_lat[0]) > _TOL or abs(hip_lat[2]) > _TOL
            or np.abs(hip_yaw[:2]).max() > _TOL or np.abs(knee[:2]).max() > _TOL
            or np.abs(ank_lat[:2]).max() > _TOL or np.abs(ank_sag).max() > _TOL):
        raise ModelDefinitionError(
            f"{leg.side} leg offsets have x/y parts the closed-form IK does not model"
        )
    for parent, child in zip(rows[:-1], rows[1:], strict=True):
        if child.parent != parent.child:
            raise ModelDefinitionError(
                f"{leg.side} leg: {child.name} must follow {parent.name} (its parent is "
                f"{child.parent!r}, not {parent.child!r})")
    sole = description.joint_by_child(leg.sole_frame)
    ft = description.joint_by_child(leg.ft_frame)
    for row in (sole, ft):
        if row.parent != leg.foot or abs(row.pos[0]) > _TOL or abs(row.pos[1]) > _TOL:
            raise ModelDefinitionError(f"{row.name} is not straight below the ankle")
    if description.joint_by_child(leg.foot).name != leg.joints[-1]:
        raise ModelDefinitionError(f"{leg.foot} is not the child of {leg.joints[-1]}")
    centre, half = sole_box(description, leg)
    return LegGeometry(
        side=leg.side,
        joints=leg.joints,
        indices=np.array([description.joint_index[j] for j in leg.joints]),
        signs=np.array(signs),
        hip=hip_sag + hip_lat,
        thigh=float(-(hip_yaw[2] + knee[2])),
        shank=float(-ank_lat[2]),
        ankle_to_sole=float(-sole.pos[2]),
        ankle_to_ft=float(-ft.pos[2]),
        lower=np.array([r.lower for r in rows]),
        upper=np.array([r.upper for r in rows]),
        sole_centre=centre,
        sole_half=half,
    )


_LAST_FK: dict[int, tuple] = {}


def leg_fk(g: LegGeometry, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ankle centre (3,) [m] and foot rotation (3, 3) in the waist frame, read-only.

    The last answer of each leg is kept: the measurement and the stabilizers ask
    for the same measured joints every control cycle.

    Args:
        g: The leg.
        q: Joint angles (6,) [rad] in chain order (``g.joints``).
    """
    q = np.asarray(q, dtype=float)
    key = q.tobytes()
    last = _LAST_FK.get(id(g))
    if last is not None and last[0] is g and last[1] == key:
        return last[2]
    q1, q2, q3, q4, q5, q6 = (q * g.signs).tolist()
    R_hip = _rot_y(q1) @ _rot_x(q2) @ _rot_z(q3)
    R_shank = R_hip @ _rot_y(q4)
    ankle = g.hip + R_hip @ np.array([0.0, 0.0, -g.thigh]) + R_shank @ np.array(
        [0.0, 0.0, -g.shank])
    R_foot = R_shank @ _rot_x(q5) @ _rot_y(q6)
    return keep_fk(g, key, ankle, R_foot)


def keep_fk(g: LegGeometry, key: bytes, ankle: np.ndarray, R_foot: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Keep ``ankle`` and ``R_foot`` as :func:`leg_fk`'s answer for the leg's joints
    (``key``: their bytes, chain order), read-only, and return them (the compiled
    measurement, :mod:`walking.robot.frames`, keeps its own)."""
    ankle.setflags(write=False)
    R_foot.setflags(write=False)
    if len(_LAST_FK) > 64:
        _LAST_FK.clear()
    _LAST_FK[id(g)] = (g, key, (ankle, R_foot))  # the leg: its id stays its own
    return ankle, R_foot


# rot_x, rot_y and rot_z on a float, entry for entry (libm's cos and sin are numpy's)
def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def sole_to_ankle(g: LegGeometry, sole_position: np.ndarray,
                  foot_rotation: np.ndarray | None = None) -> np.ndarray:
    """Ankle centre (3,) for a sole frame at ``sole_position`` (default: foot flat)."""
    R = np.eye(3) if foot_rotation is None else np.asarray(foot_rotation, dtype=float)
    up = np.array([0.0, 0.0, g.ankle_to_sole])
    return np.asarray(sole_position, dtype=float) + R @ up


def solve_leg(g: LegGeometry, ankle_position: np.ndarray, foot_yaw: float = 0.0, *,
              foot_rotation: np.ndarray | None = None) -> LegSolution:
    """Closed-form leg IK: joint angles putting the ankle at a pose in the waist frame.

    Args:
        g: The leg.
        ankle_position: Ankle centre (3,) in the waist frame [m].
        foot_yaw: Foot yaw relative to the waist [rad]; the foot is kept flat
            (parallel to the waist's x-y plane).
        foot_rotation: Full foot rotation (3, 3) in the waist frame, overriding
            ``foot_yaw`` (e.g. to keep the foot level under a tilted waist).

    Returns:
        The angles in chain order, clipped to the limits, with flags.
    """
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
    q = ((q + np.pi) % (2.0 * np.pi) - np.pi) * g.signs
    q_clipped = np.clip(q, g.lower, g.upper)
    return LegSolution(q_clipped, bool(np.any(q_clipped != q)), reachable)


#: Per axis: the flat positions of (1, c, c, -s, s) in a rotation matrix.
_ROTATION_ENTRIES = ((0, 4, 8, 5, 7), (4, 0, 8, 6, 2), (8, 0, 4, 1, 3))


def rotations(axis: int, angles: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) about x (0), y (1) or z (2) by ``angles`` (...) [rad]: the
    matrices ``walking.robot.rotations.rot_x``/``rot_y``/``rot_z`` build, entry for
    entry, for many angles at once."""
    a = np.asarray(angles, dtype=float)
    c, s = np.cos(a), np.sin(a)
    one, i, j, minus, plus = _ROTATION_ENTRIES[axis]
    R = np.zeros(a.shape + (9,))
    R[..., one] = 1.0
    R[..., i] = c
    R[..., j] = c
    R[..., minus] = -s
    R[..., plus] = s
    return R.reshape(a.shape + (3, 3))


def solve_legs(g: LegGeometry, ankle_positions: np.ndarray, foot_rotations: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`solve_leg` for many targets of one leg at once, bit for bit.

    Args:
        g: The leg.
        ankle_positions: Ankle centres (n, 3) in the waist frame [m].
        foot_rotations: Foot rotations (n, 3, 3) in the waist frame.

    Returns:
        The angles (n, 6) in chain order, clipped to the limits; whether a joint
        was clipped (n,); whether the target was within reach (n,).
    """
    return solve_targets([g] * len(foot_rotations), ankle_positions, foot_rotations)


_LEG_ARRAYS: dict[tuple[int, ...], tuple] = {}


def _leg_arrays(legs: list[LegGeometry]) -> tuple[np.ndarray, ...]:
    """Per target: the hip centres (n, 3), signs, lower and upper limits (n, 6)
    (kept for the last few lists of legs)."""
    key = tuple(id(g) for g in legs)
    found = _LEG_ARRAYS.get(key)
    if found is None:
        if len(_LEG_ARRAYS) > 64:
            _LEG_ARRAYS.clear()
        arrays = tuple(np.array([getattr(g, f) for g in legs])
                       for f in ("hip", "signs", "lower", "upper"))
        for a in arrays:
            a.setflags(write=False)
        found = _LEG_ARRAYS[key] = (*arrays, tuple(legs))  # the legs: their ids stay theirs
    return found[:4]


def solve_targets(legs: list[LegGeometry], ankle_positions: np.ndarray,
                  foot_rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`solve_leg` of ``legs[k]`` for target k, all at once (see
    :func:`solve_legs`): the matrix products are the same BLAS calls per target,
    batched; the inverse trigonometry is libm's, as in :func:`solve_leg`."""
    R_f = np.asarray(foot_rotations, dtype=float)
    n = R_f.shape[0]
    if n == 0:
        return np.zeros((0, 6)), np.zeros(0, dtype=bool), np.zeros(0, dtype=bool)
    hips, signs, low, high = _leg_arrays(legs)
    # the hip seen from each foot frame
    r = np.matmul(np.swapaxes(R_f, 1, 2),
                  (hips - np.asarray(ankle_positions, dtype=float))[..., None])[..., 0]
    rr = np.matmul(r[:, None, :], r[..., None])[:, 0, 0].tolist()  # r @ r (ddot) each
    lower_chain, reachable = [], []
    for k, (x, y, z) in enumerate(r.tolist()):
        t, s = legs[k].thigh, legs[k].shank
        cos_knee = (rr[k] - t * t - s * s) / (2.0 * t * s)
        ok = -1.0 <= cos_knee <= 1.0
        q4 = math.acos(min(max(cos_knee, -1.0), 1.0))
        vx, vz = -t * math.sin(q4), s + t * math.cos(q4)
        sin_roll = y / vz
        reachable.append(ok and abs(sin_roll) <= 1.0)
        q5 = math.asin(min(max(sin_roll, -1.0), 1.0))
        q6 = math.atan2(vx, vz * math.cos(q5)) - math.atan2(x, z)
        lower_chain.append((q4, q5, q6))
    q456 = np.array(lower_chain)
    R_hip = np.matmul(np.matmul(np.matmul(R_f, rotations(1, -q456[:, 2])),
                                rotations(0, -q456[:, 1])), rotations(1, -q456[:, 0]))
    q = np.array([(math.atan2(r02, r22), math.asin(min(max(-r12, -1.0), 1.0)),
                   math.atan2(r10, r11), *lower)
                  for (_, _, r02, r10, r11, r12, _, _, r22), lower
                  in zip(R_hip.reshape(n, 9).tolist(), lower_chain, strict=True)])
    q = ((q + np.pi) % (2.0 * np.pi) - np.pi) * signs
    q_clipped = np.clip(q, low, high)
    return q_clipped, np.any(q_clipped != q, axis=1), np.array(reachable, dtype=bool)


def leg_ik(g: LegGeometry, ankle_position: np.ndarray, foot_yaw: float = 0.0, *,
           foot_rotation: np.ndarray | None = None, warn: bool = True) -> np.ndarray:
    """Joint angles (6,) [rad] in chain order for an ankle pose in the waist frame.

    Same as :func:`solve_leg`, returning the angles only; a clipped joint or an
    unreachable target emits a :class:`JointLimitWarning` unless ``warn`` is False.
    """
    sol = solve_leg(g, ankle_position, foot_yaw, foot_rotation=foot_rotation)
    if warn and (sol.clipped or not sol.reachable):
        what = "joint clipped to its limit" if sol.reachable else "target out of reach"
        warnings.warn(f"{g.side} leg IK: {what}", JointLimitWarning, stacklevel=2)
    return sol.q


@dataclass(frozen=True, eq=False)
class RobotKinematics:
    """What the numpy glue needs of a robot description.

    Attributes:
        description: The robot.
        legs: (left, right) leg geometries.
        n_joints: Length of the joint vector (the actuated joints).
        ft_height: Height of the ankle F/T frames above the soles [m].
        imu_in_root: Rotation (3, 3) of the IMU frame in the root (waist) frame.
        contact_threshold: Normal force below which a foot is in the air [N].
    """

    description: RobotDescription
    legs: tuple[LegGeometry, LegGeometry]
    n_joints: int
    ft_height: float
    imu_in_root: np.ndarray
    contact_threshold: float

    def ankle_joints(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint-vector indices (4,) of (left roll, left pitch, right roll, right
        pitch) of the ankles, and the signs (4,) that turn a roll about the foot's
        +x or a pitch about its +y into those joints' angles."""
        idx = np.array([g.indices[k] for g in self.legs for k in (4, 5)])
        signs = np.array([g.signs[k] for g in self.legs for k in (4, 5)])
        return idx, signs


def _imu_rotation(d: RobotDescription) -> np.ndarray:
    """The IMU frame's rotation in the root frame, through the joints above it."""
    R, child = None, d.imu_body
    while child != d.root:
        row = d.joint_by_child(child)
        if row.name in d.joint_index:
            raise ModelDefinitionError(f"the IMU link {d.imu_body!r} moves with the actuated "
                                       f"joint {row.name!r}: it must be fixed to {d.root!r}")
        R = row.rotation if R is None else row.rotation @ R
        child = row.parent
    return np.eye(3) if R is None else R


@lru_cache(maxsize=64)
def kinematics(description: RobotDescription) -> RobotKinematics:
    """The description's legs and mountings, checked (cached for the last few
    descriptions)."""
    legs = tuple(leg_geometry(description, leg) for leg in description.legs)
    left = legs[0]
    return RobotKinematics(
        description=description, legs=legs, n_joints=len(description.actuated),
        ft_height=left.ankle_to_sole - left.ankle_to_ft,
        imu_in_root=_imu_rotation(description),
        contact_threshold=description.contact_threshold)


def standing_pose(kin: RobotKinematics, waist_height: float | None = None,
                  foot_half_width: float | None = None) -> np.ndarray:
    """The joint angles (actuator order) of the standing pose [rad].

    Each ankle straight below its hip centre (or ``foot_half_width`` to the side of
    the waist's centre line), the sole ``waist_height`` (default: the
    description's standing height) below the waist origin, feet flat; the joints
    the description's ``[stand]`` names at their angles, every other one at zero.
    """
    d = kin.description
    height = d.stand_waist_height if waist_height is None else waist_height
    q = np.zeros(kin.n_joints)
    for g in kin.legs:
        y = g.hip[1] if foot_half_width is None else np.sign(g.hip[1]) * foot_half_width
        ankle = np.array([g.hip[0], y, g.ankle_to_sole - height])
        q[g.indices] = leg_ik(g, ankle)
    for name, angle in d.stand_joints.items():
        q[d.joint_index[name]] = angle
    return q

