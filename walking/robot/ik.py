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
from walking.robot.kinematics import RobotKinematics, rotations, solve_leg, solve_targets
from walking.robot.rotations import rot_x, rot_y, rot_z


def roll_pitch(rotation: np.ndarray) -> tuple[float, float]:
    """Roll and pitch [rad] of a frame in its own heading frame (z-y-x Euler)."""
    R = np.asarray(rotation, dtype=float)
    yaw = np.arctan2(R[1, 0], R[0, 0])
    H = rot_z(-yaw) @ R
    return float(np.arctan2(H[2, 1], H[2, 2])), float(-np.arcsin(np.clip(H[2, 0], -1, 1)))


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
    k = targets.times.size
    q = np.tile(np.asarray(base, dtype=float), (k, 1))
    tilt = rot_y(waist_tilt[1]) @ rot_x(waist_tilt[0])
    if k == 1:  # one substep: the plain products cost less than batching them
        R_w = rot_z(targets.waist_yaw[0]) @ tilt
        exact = True
        for i, leg in enumerate(kin.legs):
            relative = R_w.T @ (targets.ankles[0, i] - targets.waist[0])
            foot = R_w.T @ rot_z(targets.foot_yaws[0, i])
            sol = solve_leg(leg, relative, foot_rotation=foot)
            q[0, leg.indices] = sol.q
            exact = exact and sol.reachable and not sol.clipped
        return q, exact
    R_w = np.matmul(rotations(2, targets.waist_yaw), tilt)  # rot_z(yaw_j) @ tilt
    R_wT = np.swapaxes(R_w, 1, 2)[:, None]  # (k, 1, 3, 3), for both legs
    relative = np.matmul(R_wT, (targets.ankles - targets.waist[:, None])[..., None])[..., 0]
    feet = np.matmul(R_wT, rotations(2, targets.foot_yaws))  # (k, leg, 3, 3)
    legs = kin.legs
    angles, clipped, reachable = solve_targets(
        [legs[i] for i in range(len(legs)) for _ in range(k)],
        np.swapaxes(relative, 0, 1).reshape(-1, 3), np.swapaxes(feet, 0, 1).reshape(-1, 3, 3))
    for i, leg in enumerate(legs):
        q[:, leg.indices] = angles[i * k:(i + 1) * k]
    return q, bool(np.all(reachable & ~clipped))
