"""What a humanoid's sensors tell: the ZMP from the ankle F/T sensors and the waist
attitude from the IMU. Numpy, the F/T ZMP and the IMU's attitude of the waist
compiled where that is bit for bit (:data:`ZMP_STAGE`, :data:`IMU_STAGE`).

Conventions (MuJoCo 4.0.1, the model of ``walking.sim.mujoco.model``): a
force/torque sensor on the sole plate reads the wrench the foot (parent) exerts on
the plate (child), in the F/T site frame and about the site; the plate is
massless, so that is minus the ground wrench. The F/T site lies ``height`` (the
description's F/T frame height, :attr:`RobotKinematics.ft_height`) above the sole,
so the centre of pressure on the sole plane is, in the site frame and on the raw
readings, ``px = -(ty + h fx) / fz``, ``py = (tx - h fy) / fz``.

The foot poses that carry each foot's centre of pressure into the world are
arguments: :func:`measured_zmp` takes them from an observation's ground-truth site
poses unless given others, e.g. :func:`ft_poses_from_joints` (forward kinematics
of the measured leg joints and the IMU attitude, relative to the waist origin).
"""

import math

import numpy as np

from walking.robot.compiled import CompiledStage
from walking.robot.kinematics import RobotKinematics, leg_fk
from walking.robot.rotations import matrix_to_quat, quat_to_matrix


def foot_cop(force: np.ndarray, torque: np.ndarray, height: float) -> np.ndarray:
    """Centre of pressure (3,) on the sole plane in the F/T site frame [m].

    Args:
        force: Raw force reading (3,) [N] in the site frame.
        torque: Raw torque reading (3,) [N m] about the site.
        height: Height of the site above the sole [m].
    """
    fx, fy, fz = np.asarray(force, dtype=float).tolist()
    tx, ty, _ = np.asarray(torque, dtype=float).tolist()
    return np.array([-(ty + height * fx) / fz, (tx - height * fy) / fz, -height])


def zmp_from_wrenches(forces: np.ndarray, torques: np.ndarray,
                      site_positions: np.ndarray, site_rotations: np.ndarray, *,
                      threshold: float, height: float) -> np.ndarray:
    """ZMP (3,) from both feet's F/T readings and site poses (any common frame).

    Each loaded foot's centre of pressure is carried into the frame of the site
    poses and the feet are averaged by their normal forces (the vertical component
    of the ground reaction, which is minus the reading). Feet with a normal force
    below ``threshold`` are ignored; with none loaded the result is NaN.

    Args:
        forces: Raw force readings (2, 3) [N], per foot (left, right).
        torques: Raw torque readings (2, 3) [N m].
        site_positions: F/T site positions (2, 3) [m].
        site_rotations: F/T site rotations (2, 3, 3) (site to frame).
        threshold: Normal force below which a foot is in the air [N].
        height: Height of the sites above the soles [m].
    """
    compiled = ZMP_STAGE()
    if compiled is not None:
        return compiled[0](*(np.ascontiguousarray(a, dtype=float) for a in (
            forces, torques, site_positions, site_rotations)), float(threshold), float(height))
    return numpy_zmp_from_wrenches(forces, torques, site_positions, site_rotations,
                                   threshold=threshold, height=height)


def numpy_zmp_from_wrenches(forces: np.ndarray, torques: np.ndarray,
                            site_positions: np.ndarray, site_rotations: np.ndarray, *,
                            threshold: float, height: float) -> np.ndarray:
    """:func:`zmp_from_wrenches` with numpy, the reference."""
    total, weighted = 0.0, np.zeros(3)
    for f, t, p, R in zip(forces, torques, site_positions, site_rotations, strict=True):
        normal = -(np.asarray(R) @ np.asarray(f))[2]
        if normal < threshold:
            continue
        weighted += normal * (np.asarray(p) + np.asarray(R) @ foot_cop(f, t, height))
        total += normal
    return weighted / total if total > 0 else np.full(3, np.nan)


def measured_zmp(observation, kin: RobotKinematics,
                 poses: tuple[np.ndarray, np.ndarray] | None = None,
                 threshold: float | None = None) -> np.ndarray:
    """ZMP (3,) [m] from an observation's ankle F/T readings.

    Args:
        observation: A ``HumanoidObservation``.
        kin: The robot (its F/T height and contact threshold).
        poses: F/T site positions (2, 3) and rotations (2, 3, 3) in the frame the
            ZMP is wanted in; by default the observation's ground-truth world
            poses (so the result is in the world frame).
        threshold: Normal force below which a foot is in the air [N] (default:
            the robot's).
    """
    if poses is None:
        poses = (observation.true_ft_positions, observation.true_ft_rotations)
    return zmp_from_wrenches(
        observation.ankle_forces, observation.ankle_torques, poses[0], poses[1],
        threshold=kin.contact_threshold if threshold is None else threshold,
        height=kin.ft_height)


def ft_poses_from_joints(kin: RobotKinematics, joint_positions: np.ndarray,
                         waist_rotation: np.ndarray | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """F/T site poses relative to the waist origin from leg forward kinematics.

    Args:
        kin: The robot.
        joint_positions: The measured joint angles (actuator order) [rad].
        waist_rotation: Waist attitude (3, 3), e.g. from
            :func:`base_orientation_from_imu`; identity gives the waist frame.

    Returns:
        Positions (2, 3) [m] and rotations (2, 3, 3), in world-aligned axes with
        the origin at the waist.
    """
    Rw = np.eye(3) if waist_rotation is None else np.asarray(waist_rotation, float)
    positions, rotations = np.zeros((2, 3)), np.zeros((2, 3, 3))
    q = np.asarray(joint_positions, dtype=float)
    for i, g in enumerate(kin.legs):
        ankle, R_foot = leg_fk(g, q[g.indices])
        down = np.array([0.0, 0.0, -g.ankle_to_ft])
        positions[i] = Rw @ (ankle + R_foot @ down)
        rotations[i] = Rw @ R_foot
    return positions, rotations


def base_orientation_from_imu(kin: RobotKinematics, quat_imu: np.ndarray) -> np.ndarray:
    """Waist attitude quaternion (w, x, y, z) from the IMU's ``framequat`` reading."""
    return matrix_to_quat(quat_to_matrix(quat_imu) @ kin.imu_in_root.T)


def waist_rotation_from_imu(kin: RobotKinematics, quat_imu: np.ndarray) -> np.ndarray:
    """Waist attitude (3, 3) from the IMU's ``framequat`` reading:
    ``quat_to_matrix(base_orientation_from_imu(kin, quat_imu))``, compiled
    (:func:`walking.robot.measure_kernel.imu_kernel`) where that is this bit for
    bit here (:data:`IMU_STAGE`)."""
    compiled = IMU_STAGE(kin)
    if compiled is None:
        return quat_to_matrix(base_orientation_from_imu(kin, quat_imu))
    kernel, mounting = compiled
    return kernel(np.ascontiguousarray(quat_imu, dtype=float), mounting)


def _load_imu_kernel(kin: RobotKinematics) -> tuple:
    from walking.robot.measure_kernel import imu_kernel
    return imu_kernel, np.ascontiguousarray(kin.imu_in_root, dtype=float)


def _imu_same_as_numpy(kin: RobotKinematics, compiled: tuple) -> bool:
    """Whether the kernel gives the numpy path's attitude to the last bit on 500
    random readings (near upright and anywhere, both signs of ``w``)."""
    kernel, mounting = compiled
    rng = np.random.default_rng(19)
    for n in range(500):
        q = rng.normal(0.0, 1.0, 4) if n % 2 else np.array([1.0, 0.0, 0.0, 0.0]) + \
            rng.normal(0.0, 0.05, 4)
        q *= rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 2.0)
        expected = quat_to_matrix(base_orientation_from_imu(kin, q))
        if kernel(q, mounting).tobytes() != expected.tobytes():
            return False
    return True


def _load_zmp_kernel() -> tuple:
    from walking.robot.measure_kernel import zmp_kernel
    return (zmp_kernel,)


def _zmp_same_as_numpy(compiled: tuple) -> bool:
    """Whether the kernel gives :func:`numpy_zmp_from_wrenches`' ZMP to the last bit
    on 500 random readings (one, both or no foot loaded; any poses)."""
    rng = np.random.default_rng(37)
    for _ in range(500):
        forces = rng.normal(0.0, 60.0, (2, 3))
        forces[:, 2] = rng.uniform(-400.0, 40.0, 2)
        torques, sites = rng.normal(0.0, 5.0, (2, 3)), rng.normal(0.0, 1.0, (2, 3))
        rotations = np.array([quat_to_matrix(rng.normal(0.0, 1.0, 4)) for _ in range(2)])
        threshold, height = float(rng.uniform(0.0, 50.0)), float(rng.uniform(0.0, 0.1))
        expected = numpy_zmp_from_wrenches(forces, torques, sites, rotations,
                                           threshold=threshold, height=height)
        got = compiled[0](forces, torques, sites, rotations, threshold, height)
        if got.tobytes() != expected.tobytes():
            return False
    return True


#: The F/T ZMP's choice of path (:mod:`walking.robot.compiled`).
ZMP_STAGE = CompiledStage("F/T ZMP", _load_zmp_kernel, _zmp_same_as_numpy)

#: The IMU attitude's choice of path per robot (:mod:`walking.robot.compiled`).
IMU_STAGE = CompiledStage("IMU attitude", _load_imu_kernel, _imu_same_as_numpy)


def tilt_of(rotation: np.ndarray) -> float:
    """Angle [rad] between a frame's z axis and the world vertical."""
    cos = float(np.asarray(rotation).reshape(3, 3)[2, 2])
    return math.acos(min(max(cos, -1.0), 1.0))
