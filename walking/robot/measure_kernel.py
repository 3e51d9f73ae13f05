"""The measurement stage of a control cycle as compiled loops (numba), bit for bit.

:func:`walking.robot.frames.numpy_measure` carries the encoders, the IMU's attitude
and the ankle F/T readings into the plan frame with numpy glue around a few small
products. The kernels here do the same operations in the same order, each small
product rounded as NumPy rounds it on this host class (:mod:`walking.robot.kernel_ops`).
The measurement takes three headings with ``arctan2`` (the support foot's, the
waist's and the feet's), between three kernels, in
:func:`walking.robot.frames.measure` (written when NumPy's ``np.arctan2`` was
taken not to be libm's; it is where the harness pins NumPy's kernels, and one
kernel could now do all three: ``docs/speed.md``):

1. :func:`legs_kernel`: both legs' forward kinematics, turned by the IMU's attitude;
2. :func:`plan_frame_kernel`: the points and rotations carried into the plan frame;
3. :func:`masses_zmp_kernel`: the model's leg masses and torso, and the ZMP.

Before them, :func:`imu_kernel` turns the IMU's reading into the waist's attitude
(:func:`walking.robot.sensors.waist_rotation_from_imu`).

:mod:`walking.robot.frames` (:mod:`walking.robot.sensors` for the IMU's) checks
them against the numpy path on random inputs before it uses them
(:mod:`walking.robot.compiled`). numba compiles each kernel for the array types of
its first call (read-only arrays too) and keeps the machine code in
``__pycache__`` (``cache=True``).
"""

import math

import numpy as np
from numba import njit

from walking.robot.kernel_ops import (
    ANKLE_TO_FT,
    SHANK,
    SIGNS,
    THIGH,
    matrix_to_quat,
    matvec,
    point_to_plan,
    product,
    quat_to_matrix,
    rotation,
    row_times_transposed,
)


@njit(cache=True)
def _leg_fk(g, q):
    """:func:`walking.robot.kinematics.leg_fk` of one leg (``g``: its row of the
    :func:`walking.robot.kernel_ops.leg_table`): the ankle (3,) and foot rotation
    (3, 3) in the waist frame."""
    signs = g[SIGNS]
    a = np.empty(6)
    for j in range(6):
        a[j] = q[j] * signs[j]
    R_hip = product(product(rotation(1, a[0]), rotation(0, a[1])), rotation(2, a[2]))
    R_shank = product(R_hip, rotation(1, a[3]))
    ankle = np.empty(3)
    thigh, shank = g[THIGH], g[SHANK]
    for r in range(3):  # R @ (0, 0, -l) is -l R[:, 2] whatever the order of the sum
        ankle[r] = (g[r] + R_hip[r, 2] * -thigh) + R_shank[r, 2] * -shank
    R_foot = product(product(R_shank, rotation(0, a[4])), rotation(1, a[5]))
    return ankle, R_foot


@njit(cache=True)
def legs_kernel(q, Rw, legs, indices):
    """Both legs' forward kinematics from the joints ``q`` (n,) [rad] and the
    waist's attitude ``Rw`` (3, 3); ``legs`` (2, 24) and ``indices`` (2, 6) from
    :func:`walking.robot.kernel_ops.leg_table`. Returns the ankles (2, 3) and foot
    rotations (2, 3, 3) in the waist frame (:func:`walking.robot.kinematics.leg_fk`),
    and turned by ``Rw``: the ankles (2, 3), the foot rotations (2, 3, 3) and the
    F/T sites (2, 3)."""
    fk_ankles, fk_feet = np.empty((2, 3)), np.empty((2, 3, 3))
    ankles, feet, fts = np.empty((2, 3)), np.empty((2, 3, 3)), np.empty((2, 3))
    chain = np.empty(6)
    for i in range(2):
        for j in range(6):
            chain[j] = q[indices[i, j]]
        fk_ankles[i], fk_feet[i] = _leg_fk(legs[i], chain)
        ankles[i] = matvec(Rw, fk_ankles[i])
        feet[i] = product(Rw, fk_feet[i])
        for r in range(3):
            fts[i, r] = ankles[i, r] - feet[i, r, 2] * legs[i, ANKLE_TO_FT]
    return fk_ankles, fk_feet, ankles, feet, fts


@njit(cache=True)
def _rows_to_plan(d, target, turn):
    """One row of ``target + D @ turn.T`` for a (k, 3) ``D``."""
    turned = row_times_transposed(d, turn)
    out = np.empty(3)
    for j in range(3):
        out[j] = target[j] + turned[j]
    return out


@njit(cache=True)
def plan_frame_kernel(anchor, target, turn, Rw, ankles, feet, fts, hips):
    """The plan frame's points and rotations (:class:`walking.robot.frames.PlanFrame`
    of ``anchor``, ``target`` and ``turn`` = ``rot_z(yaw)``): the waist origin (3,),
    its rotation (3, 3), the ankles (2, 3), the feet's rotations (2, 3, 3), the
    hips (2, 3; ``hips`` in the waist frame) and the F/T sites (2, 3)."""
    waist = point_to_plan(np.zeros(3) - anchor, target, turn)
    waist_rotation = product(turn, Rw)
    plan_ankles, plan_fts, plan_hips = np.empty((2, 3)), np.empty((2, 3)), np.empty((2, 3))
    plan_feet = np.empty((2, 3, 3))
    for i in range(2):
        plan_ankles[i] = _rows_to_plan(ankles[i] - anchor, target, turn)
        plan_fts[i] = _rows_to_plan(fts[i] - anchor, target, turn)
        plan_feet[i] = product(turn, feet[i])
        hip = row_times_transposed(hips[i], Rw)  # a row of hips @ Rw.T
        plan_hips[i] = _rows_to_plan(hip - anchor, target, turn)
    return waist, waist_rotation, plan_ankles, plan_feet, plan_hips, plan_fts


@njit(cache=True)
def masses_zmp_kernel(ankles, hips, foot_yaws, leg_offsets, waist, waist_yaw, torso_offset,
                      forces, torques, sites, site_rotations, threshold, height):
    """The model's masses (left leg, torso, right leg) (3, 2) [m] and the ZMP (3,)
    [m] (NaN with no foot loaded), as :meth:`walking.robot.mass_map.MassMap.leg_masses`,
    :func:`walking.planar.rotate` and :func:`walking.robot.sensors.zmp_from_wrenches`
    compute them (plan frame)."""
    masses = np.empty((3, 2))
    for i in range(2):
        c, s = math.cos(foot_yaws[i]), math.sin(foot_yaws[i])
        x, y = leg_offsets[i, 0], leg_offsets[i, 1]
        turned = (c * x - s * y, s * x + c * y)
        for r in range(2):
            masses[2 * i, r] = 0.5 * (ankles[i, r] + hips[i, r]) + turned[r]
    c, s = math.cos(waist_yaw), math.sin(waist_yaw)
    x, y = torso_offset[0], torso_offset[1]
    masses[1, 0] = waist[0] + (c * x - s * y)
    masses[1, 1] = waist[1] + (s * x + c * y)
    return masses, zmp_kernel(forces, torques, sites, site_rotations, threshold, height)


@njit(cache=True)
def zmp_kernel(forces, torques, sites, site_rotations, threshold, height):
    """:func:`walking.robot.sensors.zmp_from_wrenches`: the ZMP (3,) [m] from the
    feet's raw F/T readings (k, 3) and site poses (k, 3), (k, 3, 3); NaN with no
    foot loaded."""
    total, weighted = 0.0, np.zeros(3)
    for i in range(forces.shape[0]):
        R, f, t = site_rotations[i], forces[i], torques[i]
        normal = -matvec(R, f)[2]
        if normal < threshold:
            continue
        fz = f[2]
        cop = np.array([-(t[1] + height * f[0]) / fz, (t[0] - height * f[1]) / fz, -height])
        moved = matvec(R, cop)
        for r in range(3):
            weighted[r] += normal * (sites[i, r] + moved[r])
        total += normal
    if total > 0:
        return weighted / total
    return np.full(3, np.nan)


@njit(cache=True)
def imu_kernel(quat_imu, imu_in_root):
    """The waist's attitude (3, 3) from the IMU's quaternion (4,) (w, x, y, z) and its
    mounting (3, 3): :func:`walking.robot.sensors.waist_rotation_from_imu`."""
    R = product(quat_to_matrix(quat_imu), imu_in_root.T)
    return quat_to_matrix(matrix_to_quat(R))

