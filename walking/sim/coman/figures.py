"""COMAN's kinematic and inertial figures, read from the CSV tables beside this file.

The tables are COMAN's public URDF description read out as numbers (see README.md
here). This module is numpy-only: the MuJoCo model (``model.py``) and the analytic
leg kinematics (``kinematics.py``) both take their figures from it, so nothing is
typed in twice.

A URDF ``rpy`` is the extrinsic x-y-z sequence, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
"""

import csv
from dataclasses import dataclass
from functools import cache
from importlib import resources

import numpy as np

from walking.exceptions import ModelDefinitionError


@dataclass(frozen=True)
class JointRow:
    """One row of ``joints.csv``.

    Attributes:
        name: Joint name.
        type: ``"revolute"`` or ``"fixed"``.
        parent: Parent link (or frame) name.
        child: Child link (or frame) name.
        pos: Origin in the parent frame, (3,) [m].
        rpy: Orientation in the parent frame (roll, pitch, yaw) [rad].
        axis: Rotation axis in the child frame, (3,) (None for fixed joints).
        lower: Lower limit [rad] (None for fixed joints).
        upper: Upper limit [rad] (None for fixed joints).
    """

    name: str
    type: str
    parent: str
    child: str
    pos: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float] | None
    lower: float | None
    upper: float | None

    @property
    def rotation(self) -> np.ndarray:
        """Rotation (3, 3) of the child frame in the parent frame."""
        return rpy_to_matrix(self.rpy)


@dataclass(frozen=True)
class LinkRow:
    """One row of ``links.csv``.

    Attributes:
        name: Link name.
        mass: Mass [kg].
        com: Centre of mass in the link frame, (3,) [m].
        inertia: Inertia about the COM (ixx, iyy, izz, ixy, ixz, iyz) [kg m^2],
            MuJoCo's ``fullinertia`` order.
    """

    name: str
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


def _read(name: str) -> list[dict[str, str]]:
    text = resources.files(__package__).joinpath(name).read_text(encoding="utf-8")
    return list(csv.DictReader(text.splitlines()))


def _floats(row: dict[str, str], *keys: str) -> tuple[float, ...]:
    return tuple(float(row[k]) for k in keys)


@cache
def joint_table() -> dict[str, JointRow]:
    """All joints of ``joints.csv`` by name, in the table's order."""
    rows = {}
    for r in _read("joints.csv"):
        movable = r["type"] != "fixed"
        rows[r["joint"]] = JointRow(
            name=r["joint"],
            type=r["type"],
            parent=r["parent"],
            child=r["child"],
            pos=_floats(r, "x", "y", "z"),
            rpy=_floats(r, "roll", "pitch", "yaw"),
            axis=_floats(r, "axis_x", "axis_y", "axis_z") if movable else None,
            lower=float(r["lower_rad"]) if movable else None,
            upper=float(r["upper_rad"]) if movable else None,
        )
    return rows


@cache
def link_table() -> dict[str, LinkRow]:
    """All links of ``links.csv`` (those with mass) by name."""
    return {
        r["link"]: LinkRow(
            name=r["link"],
            mass=float(r["mass_kg"]),
            com=_floats(r, "com_x", "com_y", "com_z"),
            inertia=_floats(r, "ixx", "iyy", "izz", "ixy", "ixz", "iyz"),
        )
        for r in _read("links.csv")
    }


def joint_by_child(child: str) -> JointRow:
    """The joint whose child is ``child``."""
    for row in joint_table().values():
        if row.child == child:
            return row
    raise ModelDefinitionError(f"no joint in joints.csv has child {child!r}")


def rpy_to_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw to a rotation matrix: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = rpy
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) to a unit quaternion (w, x, y, z) with w >= 0."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s,
                      (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) to a rotation matrix (3, 3)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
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
