"""The planned motion of the whole robot, differentiated at the control rate.

The feed-forward torques (``walking.sim.mujoco.feedforward``) need the planned
configuration's velocity and acceleration: the waist's pose and the joint targets
the IK gives once per control period, at the period's end. The servos ramp their
targets linearly across the period, so over period ``k`` (from ``t_k`` to
``t_k + T``) the planned motion is at the middle of the ramp, with the ramp's
slope as velocity and the change of slope from the previous period as
acceleration:

    q_mid = (q_k + q_{k+1}) / 2,   qd = (q_{k+1} - q_k) / T,   qdd = (qd - qd_prev) / T

(the acceleration is centred half a period earlier than the rest; it is small
beside gravity and the feet's loads). The waist's angular velocity is that of the
rotation between the two attitudes, in the waist's frame (MuJoCo's free joint
convention); its linear velocity is in the world (plan) frame. The first period
has no previous one: its velocities and accelerations are zero. Numpy, or
compiled where that is bit for bit (:data:`MOTION_STAGE`).
"""

import math
from dataclasses import dataclass

import numpy as np

from walking.robot.compiled import CompiledStage
from walking.robot.rotations import matrix_to_quat, quat_to_matrix


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The axis times angle (3,) [rad] of a rotation matrix (3, 3)."""
    R = np.asarray(R, dtype=float)
    M = R.tolist()  # on floats: numpy's scalars round alike and cost more
    cos = min(max((float(np.trace(R)) - 1.0) / 2.0, -1.0), 1.0)
    angle = math.acos(cos)
    w = np.array([M[2][1] - M[1][2], M[0][2] - M[2][0], M[1][0] - M[0][1]])
    if angle < 1e-9:
        return 0.5 * w
    return angle / (2.0 * math.sin(angle)) * w


@dataclass(frozen=True)
class MotionSample:
    """The planned motion over one control period (see the module docstring).

    Attributes:
        waist: Waist position (3,) [m] at the period's middle.
        waist_quat: Waist attitude (w, x, y, z) at the period's end.
        q: Joint positions (n,) [rad] at the period's middle.
        base_velocity: Free-joint velocity (6,): linear (world), angular (waist frame).
        qd: Joint velocities (n,) [rad/s].
        base_acceleration: Free-joint acceleration (6,).
        qdd: Joint accelerations (n,) [rad/s^2].
    """

    waist: np.ndarray
    waist_quat: np.ndarray
    q: np.ndarray
    base_velocity: np.ndarray
    qd: np.ndarray
    base_acceleration: np.ndarray
    qdd: np.ndarray


class PlannedMotion:
    """Velocities and accelerations of the planned configuration, one period at a time.

    Args:
        dt: The control period [s].
    """

    def __init__(self, dt: float):
        self.dt = float(dt)
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._velocity: np.ndarray | None = None  # (6 + n,) of the previous period

    def update(self, waist: np.ndarray, waist_rotation: np.ndarray,
               q: np.ndarray) -> MotionSample:
        """The motion over the period that ends at this configuration.

        Args:
            waist: Planned waist position at the period's end (3,) [m].
            waist_rotation: Planned waist attitude there (3, 3).
            q: Joint targets there (n,) [rad].
        """
        compiled = MOTION_STAGE()
        return self._update(waist, waist_rotation, q, None if compiled is None else compiled[0])

    def _update(self, waist: np.ndarray, waist_rotation: np.ndarray, q: np.ndarray,
                kernels: tuple | None) -> MotionSample:
        """:meth:`update` with numpy (``kernels`` None, the reference) or through the
        kernels (:mod:`walking.robot.motion_kernel`, the angle's arccos between them,
        as :func:`rotation_vector` calls it)."""
        waist = np.asarray(waist, dtype=float)
        R = np.asarray(waist_rotation, dtype=float)
        q = np.asarray(q, dtype=float)
        if self._last is None:
            self._last = (waist, R, q)
        w0, R0, q0 = self._last
        if kernels is None:
            velocity = np.concatenate([(waist - w0) / self.dt,
                                       rotation_vector(R0.T @ R) / self.dt,
                                       (q - q0) / self.dt])
            previous = velocity if self._velocity is None else self._velocity
            acceleration = (velocity - previous) / self.dt
            middle, q_middle, quat = (waist + w0) / 2, (q + q0) / 2, matrix_to_quat(R)
        else:
            relative_cos, motion_kernel = kernels
            M, cos = relative_cos(R0, R)
            previous = self._velocity
            velocity, acceleration, middle, q_middle, quat = motion_kernel(
                np.ascontiguousarray(waist), np.ascontiguousarray(w0), M,
                math.acos(cos), np.ascontiguousarray(q), np.ascontiguousarray(q0),
                _NO_VELOCITY if previous is None else previous, previous is not None,
                np.ascontiguousarray(R), self.dt)
        self._last, self._velocity = (waist, R, q), velocity
        return MotionSample(waist=middle, waist_quat=quat, q=q_middle,
                            base_velocity=velocity[:6], qd=velocity[6:],
                            base_acceleration=acceleration[:6], qdd=acceleration[6:])


#: The kernel's previous velocity before the first period (not read).
_NO_VELOCITY = np.zeros(0)


def _load_kernels() -> tuple:
    """The compiled motion (importing it compiles it); no tables: it is the same
    for every robot."""
    from walking.robot.motion_kernel import motion_kernel, relative_cos
    return ((relative_cos, motion_kernel),)


def _same_as_numpy(compiled: tuple) -> bool:
    """Whether :meth:`PlannedMotion.update` through the kernels gives the numpy
    path's samples to the last bit over 100 random motions of 25 periods each
    (tiny, small and large turns; the first period at rest)."""
    rng = np.random.default_rng(29)
    for n in range(100):
        reference, motion = PlannedMotion(0.02), PlannedMotion(0.02)
        spread = (1e-7, 0.02, 1.0)[n % 3]
        quat = rng.normal(0.0, 1.0, 4)
        for _ in range(25):
            quat = quat + rng.normal(0.0, spread, 4)
            args = (rng.normal(0.0, 1.0, 3), quat_to_matrix(quat), rng.normal(0.0, 1.0, 23))
            expected = reference._update(*args, None)
            got = motion._update(*args, compiled[0])
            if any(getattr(expected, f).tobytes() != getattr(got, f).tobytes()
                   for f in MotionSample.__dataclass_fields__):
                return False
    return True


#: The planned motion's choice of path (:mod:`walking.robot.compiled`).
MOTION_STAGE = CompiledStage("planned motion", _load_kernels, _same_as_numpy)
