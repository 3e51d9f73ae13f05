"""Joint targets for waist and feet targets: the closed-form leg IK per substep.

Each foot's pose relative to the waist goes to
:func:`walking.robot.kinematics.solve_leg`; the other joints (waist, arms) keep the
standing pose. The waist is upright at its target heading, or tilted by a
``waist_tilt`` reference (roll, pitch): the torso-attitude stabilizer passes minus
a gain times the measured tilt, so the legs turn the trunk back upright. A target
out of reach or beyond a joint limit is clipped and reported, never raised, so a
trial can log it.
"""

import numpy as np

from walking.robot.command import PoseTargets
from walking.robot.kinematics import RobotKinematics, rotations, solve_targets
from walking.robot.rotations import rot_x, rot_y


def roll_pitch(rotation: np.ndarray) -> tuple[float, float]:
    """Roll and pitch [rad] of a frame in its own heading frame (z-y-x Euler).

    Turning the frame to its heading, ``rot_z(-yaw) @ R``, leaves its last row
    (the one they are read from) as it is, so it is read from ``R`` itself."""
    r20, r21, r22 = np.asarray(rotation, dtype=float)[2].tolist()
    return float(np.arctan2(r21, r22)), float(-np.arcsin(min(max(r20, -1.0), 1.0)))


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
    """:func:`joint_targets` of several sets of targets, each with its waist tilt,
    bit for bit, in one batched solve (one call of the closed form's numpy glue
    instead of one per set): per set, the joint targets (k, n_joints) [rad] and
    whether all were exact."""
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
