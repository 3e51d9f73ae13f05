"""The period's waist and feet targets (:mod:`walking.robot.command`) as one compiled
loop (numba), bit for bit.

:meth:`walking.robot.command.WaistFeetCommand.command` turns the period's plan
sample and the MPC's solution into the substeps' targets with about thirty numpy
calls on (k, 2) arrays: the torso's cubic, the swing foot's correction added to the
planned soles, the feet's headings' cosines and sines, the waist's heading (their
circular mean), the waist behind the torso mass, the ankles behind the soles. All
of it is elementwise, so the kernel does each element's operations in numpy's
order; ``cos``, ``sin`` and ``atan2`` are libm's, which are NumPy's where the
harness pins its kernels (``docs/speed.md``). :mod:`walking.robot.command` checks
the kernel against its numpy path on random periods of the robot before it uses it.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def command_kernel(torso0, state, jerk, powers, feet, correction, yaws, table):
    """:func:`walking.robot.command.numpy_pose_targets`: the torso mass's position
    at the period's end (2,), the waist (k, 3), its heading (k,), the ankles and the
    corrected soles (k, 2, 3).

    Args:
        torso0: The torso mass's target at the period's start (2,) [m].
        state: Its ``(p, v, a)`` per plane (2, 3); ``jerk`` its jerk (2,).
        powers: ``tau``, ``tau^2``, ``tau^3`` of the substeps (3, k).
        feet: The plan's sole centres (k, 2, 3); ``correction`` the swing foot's
            (k, 2, 2); ``yaws`` the feet's headings (k, 2).
        table: :func:`walking.robot.command.command_table` of the robot.
    """
    k = powers.shape[1]
    ox, oy, waist_height, ankle_height = table[0], table[1], table[2], table[3]
    torso = np.empty((k, 2))
    waist = np.empty((k, 3))
    waist_yaw = np.empty(k)
    ankles = np.empty((k, 2, 3))
    soles = np.empty((k, 2, 3))
    for r in range(k):
        tau, tau2, tau3 = powers[0, r], powers[1, r], powers[2, r]
        for p in range(2):
            torso[r, p] = torso0[p] + ((state[p, 1] * tau + state[p, 2] * tau2 / 2)
                                       + jerk[p] * tau3 / 6)
        c0, s0 = math.cos(yaws[r, 0]), math.sin(yaws[r, 0])
        c1, s1 = math.cos(yaws[r, 1]), math.sin(yaws[r, 1])
        heading = math.atan2(s0 + s1, c0 + c1)
        waist_yaw[r] = heading
        c, s = math.cos(heading), math.sin(heading)
        waist[r, 0] = torso[r, 0] - (c * ox - s * oy)
        waist[r, 1] = torso[r, 1] - (s * ox + c * oy)
        waist[r, 2] = waist_height
        for i in range(2):
            c, s = (c0, s0) if i == 0 else (c1, s1)
            x, y = table[4 + 2 * i], table[5 + 2 * i]
            sx = feet[r, i, 0] + correction[r, i, 0]
            sy = feet[r, i, 1] + correction[r, i, 1]
            sz = feet[r, i, 2]
            soles[r, i, 0], soles[r, i, 1], soles[r, i, 2] = sx, sy, sz
            ankles[r, i, 0] = sx - (c * x - s * y)
            ankles[r, i, 1] = sy - (s * x + c * y)
            ankles[r, i, 2] = sz + ankle_height
    return torso[k - 1].copy(), waist, waist_yaw, ankles, soles
