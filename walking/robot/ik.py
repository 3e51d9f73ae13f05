"""Joint targets for waist and feet targets: the closed-form leg IK per substep.

Each foot's pose relative to the waist goes to
:func:`walking.robot.kinematics.solve_leg`; the other joints (waist, arms) keep the
standing pose. The waist is upright at its target heading, or tilted by a
``waist_tilt`` reference (roll, pitch): the torso-attitude stabilizer passes minus
a gain times the measured tilt, so the legs turn the trunk back upright. A target
out of reach or beyond a joint limit is clipped and reported, never raised, so a
trial can log it.

Two paths give the same joint targets to the last bit: the numpy glue around the
closed form (:func:`numpy_joint_targets_of`, the reference) and the same
operations compiled as one loop (:mod:`walking.robot.ik_kernel`, numba), about ten
times faster on a cycle's few targets. :func:`joint_targets_of` takes the compiled
one where it is the numpy one's bit for bit on this machine (:data:`IK_STAGE`,
:mod:`walking.robot.compiled`): it compares them on :data:`CHECK_CYCLES` random
cycles of the robot before its first use, and keeps numpy where they differ (a
CPU or BLAS that rounds small products in another order), where numba is
missing, or where the environment sets ``TMH_COMPILED=0``. :func:`ik_path` says
which one runs.
"""

import math

import numpy as np

from walking.robot.command import PoseTargets
from walking.robot.compiled import CompiledStage
from walking.robot.kinematics import (
    RobotKinematics,
    leg_fk,
    rotations,
    solve_targets,
    standing_pose,
)
from walking.robot.rotations import rot_x, rot_y, rot_z

#: Random cycles on which the compiled IK must equal the numpy path before it is used.
CHECK_CYCLES = 300


def roll_pitch(rotation: np.ndarray) -> tuple[float, float]:
    """Roll and pitch [rad] of a frame in its own heading frame (z-y-x Euler).

    Turning the frame to its heading, ``rot_z(-yaw) @ R``, leaves its last row
    (the one they are read from) as it is, so it is read from ``R`` itself."""
    r20, r21, r22 = np.asarray(rotation, dtype=float)[2].tolist()
    return math.atan2(r21, r22), -math.asin(min(max(r20, -1.0), 1.0))


def joint_targets(kin: RobotKinematics, targets: PoseTargets, base: np.ndarray,
                  waist_tilt: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, bool]:
    """Joint targets (k, n_joints) [rad] for each substep, and whether all were exact.

    Every substep of both legs is solved at once (bit for bit :func:`solve_leg`
    per substep and leg, as :func:`~walking.robot.kinematics.solve_legs`).

    Args:
        kin: The robot's legs.
        targets: Waist and feet targets (plan frame).
        base: The joint angles the legs' are written into (the standing pose: the
            other joints stay there).
        waist_tilt: Waist roll and pitch reference [rad] in its heading frame
            (feet stay flat and where the targets put them).
    """
    return joint_targets_of(kin, [(targets, waist_tilt)], base)[0]


def joint_targets_of(kin: RobotKinematics,
                     poses: list[tuple[PoseTargets, tuple[float, float]]], base: np.ndarray
                     ) -> list[tuple[np.ndarray, bool]]:
    """:func:`joint_targets` of several sets of targets, each with its waist tilt:
    per set, the joint targets (k, n_joints) [rad] and whether all were exact.
    Compiled where that is bit for bit the numpy path (module docstring)."""
    compiled = IK_STAGE(kin)
    if compiled is None:
        return numpy_joint_targets_of(kin, poses, base)
    kernel, table, indices = compiled
    base = np.ascontiguousarray(base, dtype=float)
    return [kernel(np.asarray(t.waist, dtype=float), np.asarray(t.waist_yaw, dtype=float),
                   np.asarray(t.ankles, dtype=float), np.asarray(t.foot_yaws, dtype=float),
                   float(roll), float(pitch), base, table, indices)
            for t, (roll, pitch) in poses]


def ik_path(kin: RobotKinematics) -> str:
    """Which path :func:`joint_targets_of` takes for ``kin``'s robot here:
    ``"compiled"`` or ``"numpy"``."""
    return IK_STAGE.path(kin)


def _load_kernel(kin: RobotKinematics) -> tuple:
    """The compiled IK and ``kin``'s leg tables (importing it compiles it)."""
    from walking.robot.ik_kernel import joint_targets_kernel
    from walking.robot.kernel_ops import leg_table
    return (joint_targets_kernel, *leg_table(kin.legs))


def _same_as_numpy(kin: RobotKinematics, compiled: tuple) -> bool:
    """Whether the compiled IK gives the numpy path's joint targets and flags to the
    last bit on :data:`CHECK_CYCLES` random cycles about the standing pose (one
    and three substeps, targets near and beyond reach)."""
    kernel, table, indices = compiled
    rng = np.random.default_rng(13)
    stand = standing_pose(kin)
    feet = np.array([leg_fk(g, stand[g.indices])[0] for g in kin.legs])  # waist frame
    for n in range(CHECK_CYCLES):
        k, spread = 1 + 2 * (n % 2), (0.02, 0.12)[n % 3 == 0]
        yaw = rng.uniform(-np.pi, np.pi, k)
        waist = rng.uniform(-1.0, 1.0, (k, 3))
        ankles = np.array([w + (feet + rng.normal(0.0, spread, (2, 3))) @ rot_z(a).T
                           for w, a in zip(waist, yaw, strict=True)])
        targets = PoseTargets(np.zeros(k), waist, yaw, ankles,
                              yaw[:, None] + rng.uniform(-0.3, 0.3, (k, 2)), ankles,
                              np.zeros((k, 2)), np.zeros(k, dtype=bool), np.zeros(k, dtype=int))
        roll, pitch = rng.uniform(-0.15, 0.15, 2)
        q, exact = numpy_joint_targets_of(kin, [(targets, (roll, pitch))], stand)[0]
        q_c, exact_c = kernel(waist, yaw, ankles, targets.foot_yaws, float(roll), float(pitch),
                              stand, table, indices)
        if q.tobytes() != q_c.tobytes() or exact != exact_c:
            return False
    return True


#: The IK's choice of path per robot (:mod:`walking.robot.compiled`).
IK_STAGE = CompiledStage("IK", _load_kernel, _same_as_numpy)


def numpy_joint_targets_of(kin: RobotKinematics,
                           poses: list[tuple[PoseTargets, tuple[float, float]]],
                           base: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """:func:`joint_targets_of` with numpy, the reference: all sets in one batched
    solve (one call of the closed form's numpy glue instead of one per set)."""
    sizes = [targets.times.size for targets, _ in poses]
    tilts = [rot_y(tilt[1]) @ rot_x(tilt[0]) for _, tilt in poses]
    yaws = np.concatenate([targets.waist_yaw for targets, _ in poses])
    # rot_z(yaw_j) @ the tilt of its set
    R_w = np.matmul(rotations(2, yaws), np.repeat(np.array(tilts), sizes, axis=0))
    waist = np.concatenate([targets.waist for targets, _ in poses])
    ankles = np.concatenate([targets.ankles for targets, _ in poses])
    foot_yaws = np.concatenate([targets.foot_yaws for targets, _ in poses])
    R_wT = np.swapaxes(R_w, 1, 2)[:, None]  # (K, 1, 3, 3), for both legs
    relative = np.matmul(R_wT, (ankles - waist[:, None])[..., None])[..., 0]
    feet = np.matmul(R_wT, rotations(2, foot_yaws))  # (K, leg, 3, 3)
    legs, n = kin.legs, len(yaws)
    angles, clipped, reachable = solve_targets(
        [legs[i] for i in range(len(legs)) for _ in range(n)],
        np.swapaxes(relative, 0, 1).reshape(-1, 3), np.swapaxes(feet, 0, 1).reshape(-1, 3, 3))
    angles = angles.reshape(len(legs), n, 6)
    exact = (reachable & ~clipped).reshape(len(legs), n)
    out, start = [], 0
    for k in sizes:
        q = np.tile(np.asarray(base, dtype=float), (k, 1))
        for i, leg in enumerate(legs):
            q[:, leg.indices] = angles[i, start:start + k]
        out.append((q, bool(np.all(exact[:, start:start + k]))))
        start += k
    return out
