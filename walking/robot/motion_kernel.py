"""The planned motion's differentiation (:mod:`walking.robot.joint_control`) as
compiled loops (numba), bit for bit.

:meth:`walking.robot.joint_control.PlannedMotion.update` runs twice a control
period (the commanded and the planned configuration, for the feed-forward) as
numpy glue around one 3 x 3 product and an ``arccos`` (libm's ``math.acos``, which
NumPy's ``np.arccos`` is only where the harness pins NumPy's kernels:
``docs/speed.md``). It is two kernels with that call between them (one could now
do both): :func:`relative_cos` (the rotation between the two
attitudes and its angle's cosine) and :func:`motion_kernel` (the rotation vector,
the velocities and accelerations, the middle of the ramp and the attitude's
quaternion). Each small product is rounded as NumPy rounds it here
(:mod:`walking.robot.kernel_ops`); :mod:`walking.robot.joint_control` checks the
kernels against its numpy path on random motions before it uses them.
"""

import math

import numpy as np
from numba import njit

from walking.robot.kernel_ops import matrix_to_quat, product


@njit(cache=True)
def relative_cos(R0, R):
    """``R0.T @ R`` (3, 3) and the cosine of its angle, clipped to [-1, 1]
    (:func:`walking.robot.joint_control.rotation_vector`'s first half)."""
    M = product(R0.T, R)
    cos = min(max(((M[0, 0] + M[1, 1]) + M[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    return M, cos


@njit(cache=True)
def motion_kernel(waist, w0, M, angle, q, q0, previous, has_previous, R, dt):
    """:meth:`walking.robot.joint_control.PlannedMotion.update` after the angle
    ``angle`` [rad] of ``M`` (:func:`relative_cos`): the velocity (6 + n,) (linear,
    angular, joints), the acceleration (6 + n,) from ``previous`` (the last
    velocity, when ``has_previous``), the waist (3,) and joints (n,) at the middle
    of the ramp, and the quaternion (4,) of ``R``."""
    n = q.shape[0]
    velocity = np.empty(6 + n)
    for r in range(3):
        velocity[r] = (waist[r] - w0[r]) / dt
    w = (M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1])
    scale = 0.5 if angle < 1e-9 else angle / (2.0 * math.sin(angle))
    for r in range(3):
        velocity[3 + r] = (scale * w[r]) / dt
    for j in range(n):
        velocity[6 + j] = (q[j] - q0[j]) / dt
    acceleration = np.empty(6 + n)
    for j in range(6 + n):
        before = previous[j] if has_previous else velocity[j]
        acceleration[j] = (velocity[j] - before) / dt
    middle, q_middle = np.empty(3), np.empty(n)
    for r in range(3):
        middle[r] = (waist[r] + w0[r]) / 2
    for j in range(n):
        q_middle[j] = (q[j] + q0[j]) / 2
    return velocity, acceleration, middle, q_middle, matrix_to_quat(R)
