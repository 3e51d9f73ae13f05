"""What COMAN's sensors tell: the ZMP from the ankle F/T sensors, the waist attitude
from the IMU, and a fall detector. All numpy functions except :func:`fallen`,
which reads an ``MjData``.

Conventions (MuJoCo 4.0.1): a force/torque sensor on the sole plate reads the
wrench the foot (parent) exerts on the plate (child), in the F/T site frame and
about the site; the plate is massless, so that is minus the ground wrench. The
F/T site lies ``FT_HEIGHT`` (0.025 m) above the sole, so the centre of pressure on
the sole plane is, in the site frame and on the raw readings,
``px = -(ty + h fx) / fz``, ``py = (tx - h fy) / fz``.

The foot poses that carry each foot's centre of pressure into the world are
arguments: :func:`measured_zmp` takes them from an observation's ground-truth site
poses unless given others, e.g. :func:`ft_poses_from_joints` (forward kinematics
of the measured leg joints and the IMU attitude, relative to the waist origin).
"""

import math

import mujoco
import numpy as np

from walking.sim.coman.constants import (
    FEET,
    LEG_SLICES,
    ROOT_BODY,
    SOLE_GEOMS,
    SOLE_SITES,
)
from walking.sim.coman.figures import joint_table, matrix_to_quat, quat_to_matrix
from walking.sim.coman.kinematics import leg_fk, leg_geometry
from walking.sim.coman.model import STAND_WAIST_HEIGHT

#: Height of the ankle F/T frame above the sole [m], from joints.csv.
FT_HEIGHT = leg_geometry("left").ankle_to_sole - leg_geometry("left").ankle_to_ft
#: Rotation of the IMU frame in the waist frame (x_imu = y_waist, y_imu = z_waist,
#: z_imu = x_waist), from joints.csv's imu_joint.
IMU_IN_WAIST = joint_table()["imu_joint"].rotation
#: Normal force [N] below which a foot counts as in the air (about 3 % of the weight).
CONTACT_THRESHOLD = 10.0
#: Fall criteria: waist below this fraction of its standing height above the lower
#: sole, or tilted more than this [rad].
FALL_HEIGHT_FRACTION = 0.6
FALL_TILT = math.radians(45.0)


def foot_cop(force: np.ndarray, torque: np.ndarray, height: float = FT_HEIGHT
             ) -> np.ndarray:
    """Centre of pressure (3,) on the sole plane in the F/T site frame [m].

    Args:
        force: Raw force reading (3,) [N] in the site frame.
        torque: Raw torque reading (3,) [N m] about the site.
        height: Height of the site above the sole [m].
    """
    fx, fy, fz = force
    tx, ty, _ = torque
    return np.array([-(ty + height * fx) / fz, (tx - height * fy) / fz, -height])


def zmp_from_wrenches(forces: np.ndarray, torques: np.ndarray,
                      site_positions: np.ndarray, site_rotations: np.ndarray,
                      threshold: float = CONTACT_THRESHOLD,
                      height: float = FT_HEIGHT) -> np.ndarray:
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
    total, weighted = 0.0, np.zeros(3)
    for f, t, p, R in zip(forces, torques, site_positions, site_rotations, strict=True):
        normal = -(np.asarray(R) @ np.asarray(f))[2]
        if normal < threshold:
            continue
        weighted += normal * (np.asarray(p) + np.asarray(R) @ foot_cop(f, t, height))
        total += normal
    return weighted / total if total > 0 else np.full(3, np.nan)


def measured_zmp(observation, poses: tuple[np.ndarray, np.ndarray] | None = None,
                 threshold: float = CONTACT_THRESHOLD) -> np.ndarray:
    """ZMP (3,) [m] from an observation's ankle F/T readings.

    Args:
        observation: A ``HumanoidObservation``.
        poses: F/T site positions (2, 3) and rotations (2, 3, 3) in the frame the
            ZMP is wanted in; by default the observation's ground-truth world
            poses (so the result is in the world frame).
        threshold: Normal force below which a foot is in the air [N].
    """
    if poses is None:
        poses = (observation.true_ft_positions, observation.true_ft_rotations)
    return zmp_from_wrenches(observation.ankle_forces, observation.ankle_torques,
                             poses[0], poses[1], threshold)


def ft_poses_from_joints(joint_positions: np.ndarray,
                         waist_rotation: np.ndarray | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """F/T site poses relative to the waist origin from leg forward kinematics.

    Args:
        joint_positions: The 23 measured joint angles (actuator order) [rad].
        waist_rotation: Waist attitude (3, 3), e.g. from
            :func:`base_orientation_from_imu`; identity gives the waist frame.

    Returns:
        Positions (2, 3) [m] and rotations (2, 3, 3), in world-aligned axes with
        the origin at the waist.
    """
    Rw = np.eye(3) if waist_rotation is None else np.asarray(waist_rotation, float)
    positions, rotations = np.zeros((2, 3)), np.zeros((2, 3, 3))
    q = np.asarray(joint_positions, dtype=float)
    for i, side in enumerate(FEET):
        ankle, R_foot = leg_fk(side, q[LEG_SLICES[side]])
        down = np.array([0.0, 0.0, -leg_geometry(side).ankle_to_ft])
        positions[i] = Rw @ (ankle + R_foot @ down)
        rotations[i] = Rw @ R_foot
    return positions, rotations


def base_orientation_from_imu(quat_imu: np.ndarray) -> np.ndarray:
    """Waist attitude quaternion (w, x, y, z) from the IMU's ``framequat`` reading."""
    return matrix_to_quat(quat_to_matrix(quat_imu) @ IMU_IN_WAIST.T)


def tilt_of(rotation: np.ndarray) -> float:
    """Angle [rad] between a frame's z axis and the world vertical."""
    cos = float(np.asarray(rotation).reshape(3, 3)[2, 2])
    return math.acos(min(max(cos, -1.0), 1.0))


def fallen(data, stand_height: float | None = None) -> str | None:
    """Why the robot in ``data`` (an ``MjData`` of COMAN) counts as fallen, or None.

    Criteria: the waist origin below ``FALL_HEIGHT_FRACTION`` of ``stand_height``
    above the lower sole frame (so terrain height does not matter); the waist
    tilted more than ``FALL_TILT``; or any contact of a robot geom other than a
    sole (which needs shapes other than the soles to collide; in the default
    model only the soles do).

    Args:
        data: The simulation state (its ``model`` attribute names the geoms).
        stand_height: Standing waist height above the soles [m] (default: the
            model builder's ``STAND_WAIST_HEIGHT``).
    """
    m = data.model
    stand = STAND_WAIST_HEIGHT if stand_height is None else stand_height
    waist = m.body(ROOT_BODY).id
    sole_z = min(float(data.site_xpos[m.site(SOLE_SITES[s]).id][2]) for s in FEET)
    if data.xpos[waist][2] - sole_z < FALL_HEIGHT_FRACTION * stand:
        return "waist_low"
    if tilt_of(data.xmat[waist]) > FALL_TILT:
        return "tilt"
    soles = {m.geom(SOLE_GEOMS[s]).id for s in FEET}
    for i in range(data.ncon):
        for g in (data.contact[i].geom1, data.contact[i].geom2):
            if m.geom_bodyid[g] != 0 and g not in soles:
                return f"contact:{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)}"
    return None
