"""The foot damping control (:mod:`walking.robot.ankle_compliance`) as compiled loops
(numba), bit for bit.

Each control period the foot stabilizers turn the plan's centres of pressure into
each foot's F/T site frame (:func:`planned_points_kernel`) and advance the ankle
offsets by the torque errors about them (:func:`ankle_update_kernel`): a few dozen
floating-point operations behind some twenty small numpy calls. The kernels do the
same operations in the same order (``cos`` and ``sin`` are libm's in NumPy too, and
no product is longer than two terms); :mod:`walking.robot.ankle_compliance` checks
them against its numpy path on random inputs before it uses them.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def planned_points_kernel(cops, soles, foot_yaws, sole_offsets):
    """:func:`walking.robot.ankle_compliance.planned_points`: the plan's centres of
    pressure (2, 2) [m] in each foot's F/T site frame."""
    out = np.empty((2, 2))
    for i in range(2):
        d0, d1 = cops[i, 0] - soles[i, 0], cops[i, 1] - soles[i, 1]
        c, s = math.cos(foot_yaws[i]), math.sin(foot_yaws[i])
        out[i, 0] = (c * d0 + s * d1) + sole_offsets[i, 0]
        out[i, 1] = (-s * d0 + c * d1) + sole_offsets[i, 1]
    return out


@njit(cache=True)
def ankle_update_kernel(forces, torques, points, offsets, height, damping, leak, air_leak,
                        contact, max_rad, dt):
    """:meth:`walking.robot.ankle_compliance.AnkleCompliance.update`: the offsets
    (2, 2) [rad] after ``dt`` [s] from ``offsets``, by the raw F/T readings (2, 3)
    and the desired centres of pressure ``points`` (2, 2) [m]."""
    out = np.empty((2, 2))
    z = -height
    for i in range(2):
        fx, fy, fz = -forces[i, 0], -forces[i, 1], -forces[i, 2]
        tx, ty = -torques[i, 0], -torques[i, 1]
        x, y = points[i, 0], points[i, 1]
        error = (tx - (y * fz - z * fy), ty - (z * fx - x * fz))
        loaded = fz > contact
        tau = leak if loaded else air_leak
        for r in range(2):
            rate = error[r] / damping if loaded else 0.0
            v = (offsets[i, r] + dt * rate) / (1.0 + dt / tau)
            if v < -max_rad:
                v = -max_rad
            elif v > max_rad:
                v = max_rad
            out[i, r] = v
    return out
