"""The IK stage of a control cycle as one compiled loop (numba), bit for bit.

:func:`walking.robot.ik.joint_targets_of` turns waist and feet targets into joint
targets with numpy glue around the closed form
(:func:`walking.robot.kinematics.solve_targets`): for the four targets of a cycle
that glue, not the arithmetic, is most of its cost. :func:`joint_targets_kernel`
does the same operations in the same order as one loop over the substeps, so that
its results are the numpy path's to the last bit: the closed form calls libm's
``acos``, ``asin`` and ``atan2`` through Python's ``math``, as numba does
(:func:`walking.robot.ik.roll_pitch`, outside, does too: NumPy's own are libm's
only where the harness pins NumPy's kernels, ``docs/speed.md``), ``cos`` and
``sin`` are libm's either way, elementwise operations round alike, and each small product is rounded
as NumPy rounds it on this host class (:mod:`walking.robot.kernel_ops`; a
transposed matrix times a vector is a plain sum in order). :mod:`walking.robot.ik`
checks the kernel against the numpy path on random cycles before it uses it, and
keeps the numpy path where they differ (another CPU, another BLAS kernel) or
numba is missing.

numba compiles :func:`joint_targets_kernel` when this module is imported (about 7 s
the first time on a machine; ``cache=True`` keeps the machine code in
``__pycache__``, and later imports take 0.3-0.6 s, numba's own included), which is
why :mod:`walking.robot.ik` imports it on first use only.
"""

import math

import numpy as np
from numba import njit

from walking.robot.kernel_ops import (
    HIP,
    LOWER,
    SHANK,
    SIGNS,
    THIGH,
    UPPER,
    product,
    rotation,
)


@njit(cache=True)
def _solve_leg(hip, signs, low, high, thigh, shank, ankle, R_f, q, indices):
    """The closed form of :func:`walking.robot.kinematics.solve_targets` for one
    target: the ankle (3,) and foot rotation (3, 3) in the waist frame; the leg's
    clipped angles are written into ``q`` at ``indices`` (6,). Returns whether the
    target was reached exactly (within reach, no joint clipped)."""
    d0, d1, d2 = hip[0] - ankle[0], hip[1] - ankle[1], hip[2] - ankle[2]
    # the hip in the foot frame: R_f.T @ d, plain sums
    x = R_f[0, 0] * d0 + R_f[1, 0] * d1 + R_f[2, 0] * d2
    y = R_f[0, 1] * d0 + R_f[1, 1] * d1 + R_f[2, 1] * d2
    z = R_f[0, 2] * d0 + R_f[1, 2] * d1 + R_f[2, 2] * d2
    t, s = thigh, shank
    cos_knee = (x * x + y * y + z * z - t * t - s * s) / (2.0 * t * s)
    exact = -1.0 <= cos_knee <= 1.0
    q4 = math.acos(min(max(cos_knee, -1.0), 1.0))
    vx, vz = -t * math.sin(q4), s + t * math.cos(q4)
    sin_roll = y / vz
    exact = exact and abs(sin_roll) <= 1.0
    q5 = math.asin(min(max(sin_roll, -1.0), 1.0))
    q6 = math.atan2(vx, vz * math.cos(q5)) - math.atan2(x, z)
    R = product(product(product(R_f, rotation(1, -q6)), rotation(0, -q5)),
                 rotation(1, -q4))
    chain = (math.atan2(R[0, 2], R[2, 2]), math.asin(min(max(-R[1, 2], -1.0), 1.0)),
             math.atan2(R[1, 0], R[1, 1]), q4, q5, q6)
    for j in range(6):
        a = ((chain[j] + math.pi) % (2.0 * math.pi) - math.pi) * signs[j]
        b = min(max(a, low[j]), high[j])
        exact = exact and b == a
        q[indices[j]] = b
    return exact


@njit("Tuple((float64[:, ::1], boolean))(float64[:, :], float64[:], float64[:, :, :], "
      "float64[:, :], float64, float64, float64[::1], float64[:, ::1], int64[:, ::1])",
      cache=True)
def joint_targets_kernel(waist, waist_yaw, ankles, foot_yaws, roll, pitch, base, legs,
                         indices):
    """:func:`walking.robot.ik.joint_targets` of one set of targets, compiled.

    Args:
        waist: Waist origins (k, 3) [m], plan frame.
        waist_yaw: Waist headings (k,) [rad].
        ankles: Ankle centres (k, 2, 3) [m] (left, right).
        foot_yaws: Foot headings (k, 2) [rad].
        roll, pitch: The waist's tilt reference [rad].
        base: The joint vector the legs' angles are written into (n,) [rad].
        legs: Per leg its figures (2, 24)
            (:func:`walking.robot.kernel_ops.leg_table`).
        indices: Per leg its joints' places in the joint vector (2, 6).

    Returns:
        Joint targets (k, n) [rad] and whether every target was reached exactly.
    """
    k = waist_yaw.shape[0]
    q = np.empty((k, base.shape[0]))
    exact = True
    tilt = product(rotation(1, pitch), rotation(0, roll))
    d = np.empty(3)
    for j in range(k):
        R_w = product(rotation(2, waist_yaw[j]), tilt)
        R_wT = R_w.T
        q[j] = base
        for i in range(2):
            for r in range(3):
                d[r] = ankles[j, i, r] - waist[j, r]
            relative = np.empty(3)
            for r in range(3):  # R_w.T @ d: a transposed view, plain sums
                relative[r] = R_wT[r, 0] * d[0] + R_wT[r, 1] * d[1] + R_wT[r, 2] * d[2]
            R_f = product(R_wT, rotation(2, foot_yaws[j, i]))
            g = legs[i]
            exact = _solve_leg(g[HIP], g[SIGNS], g[LOWER], g[UPPER], g[THIGH], g[SHANK],
                               relative, R_f, q[j], indices[i]) and exact
    return q, exact

