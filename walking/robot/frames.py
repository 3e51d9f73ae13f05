"""Measurements in the plan frame, from the robot's own sensors.

The feet slip (about 10 cm in 20 s on COMAN), so the world frame and the frame the
footsteps were planned in drift apart; a controller that compares its references
with world positions drags the robot back to where it started. Here every
measurement is anchored at the support foot instead: the chain from the support
ankle through the measured joints (closed-form leg kinematics) and the IMU's
attitude gives each point relative to that ankle, and the ankle is put at its
*planned* pose (position and yaw). The same transform carries ground truth into
the plan frame for metrics (anchored at the true support ankle).

Per-side arrays are ordered (left, right); positions are (x, y, z) [m].
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from walking.planar import rotate
from walking.robot.compiled import CompiledStage
from walking.robot.kinematics import RobotKinematics, keep_fk, leg_fk, standing_pose
from walking.robot.mass_map import MassMap
from walking.robot.rotations import quat_to_matrix, rot_z
from walking.robot.sensors import zmp_from_wrenches


def yaw_of(rotation: np.ndarray) -> float:
    """Heading [rad] of a frame's x axis projected on the ground."""
    R = np.asarray(rotation)
    return math.atan2(R[1, 0], R[0, 0])  # libm's: NumPy's too, pinned (docs/speed.md)


@dataclass(frozen=True)
class PlanFrame:
    """``x_plan = target + Rz(yaw) (x - anchor)``: a point known relative to the
    support ankle (``anchor``) carried to where the plan puts that ankle.

    Attributes:
        anchor: The support ankle in the source coordinates, (3,) [m].
        target: The planned support ankle in the plan frame, (3,) [m].
        yaw: Planned minus actual heading of the support foot [rad].
    """

    anchor: np.ndarray
    target: np.ndarray
    yaw: float

    @classmethod
    def at_support(cls, planned_ankle: np.ndarray, planned_yaw: float,
                   ankle: np.ndarray, foot_rotation: np.ndarray) -> "PlanFrame":
        """The frame that puts the support ankle (``ankle``, ``foot_rotation`` in
        the source coordinates) at its planned pose."""
        return cls(np.asarray(ankle, dtype=float), np.asarray(planned_ankle, dtype=float),
                   planned_yaw - yaw_of(foot_rotation))

    @cached_property
    def _turn(self) -> np.ndarray:
        """``rot_z(yaw)``, built once per frame."""
        return rot_z(self.yaw)

    def point(self, x: np.ndarray) -> np.ndarray:
        """Points (..., 3) from source to plan coordinates."""
        return self.target + (np.asarray(x, dtype=float) - self.anchor) @ self._turn.T

    def rotation(self, R: np.ndarray) -> np.ndarray:
        """Rotations (..., 3, 3) from source to plan coordinates."""
        return self._turn @ R


@dataclass(frozen=True)
class Measurement:
    """What the sensors say, in the plan frame.

    Attributes:
        waist: Waist origin (3,) [m].
        waist_yaw: Waist heading [rad].
        waist_rotation: Waist attitude (3, 3).
        ankles: Ankle centres (2, 3) [m].
        foot_yaws: Foot headings (2,) [rad].
        masses: The model's masses (left leg, torso, right leg), (3, 2) [m]; the
            "torso" is the model's torso mass or, for the LIPM, its COM.
        zmp: ZMP from the ankle force/torque sensors (2,) [m]; NaN with no foot
            loaded.
        frame: The transform used.
    """

    waist: np.ndarray
    waist_yaw: float
    waist_rotation: np.ndarray
    ankles: np.ndarray
    foot_yaws: np.ndarray
    masses: np.ndarray
    zmp: np.ndarray
    frame: PlanFrame

    @cached_property
    def measured(self) -> np.ndarray:
        """The framework's measurement vector: (left, torso, right, ZMP) per plane,
        of shape (2, 4) [m] (built once per measurement; read-only)."""
        out = np.concatenate([self.masses, self.zmp[None]], axis=0).T
        out.setflags(write=False)
        return out


def measure(kin: RobotKinematics, mass_map: MassMap, joint_positions: np.ndarray,
            waist_rotation: np.ndarray, ankle_forces: np.ndarray, ankle_torques: np.ndarray,
            stance: int, planned_ankle: np.ndarray, planned_yaw: float,
            threshold: float | None = None) -> Measurement:
    """Mass positions and ZMP in the plan frame from encoders, IMU and ankle F/T.

    Compiled (:mod:`walking.robot.measure_kernel`) where that is bit for bit
    :func:`numpy_measure`, the reference, on this machine (:data:`MEASURE_STAGE`).

    Args:
        kin: The robot's legs and F/T mounting.
        mass_map: Where the model's masses are on the robot.
        joint_positions: The measured joint angles (actuator order) [rad].
        waist_rotation: Waist attitude (3, 3), e.g. from the IMU.
        ankle_forces: Raw ankle F/T forces (2, 3) [N].
        ankle_torques: Raw ankle F/T torques (2, 3) [N m].
        stance: Support foot (0 left, 1 right).
        planned_ankle: Where the plan puts the support ankle (3,) [m].
        planned_yaw: The support foot's planned heading [rad].
        threshold: Normal force below which a foot is in the air [N] (default: the
            robot's).
    """
    compiled = MEASURE_STAGE(kin, mass_map)
    if compiled is None:
        return numpy_measure(kin, mass_map, joint_positions, waist_rotation, ankle_forces,
                             ankle_torques, stance, planned_ankle, planned_yaw, threshold)
    return _compiled_measure(compiled, kin, joint_positions, waist_rotation, ankle_forces,
                             ankle_torques, stance, planned_ankle, planned_yaw, threshold)


def _compiled_measure(compiled: tuple, kin: RobotKinematics, joint_positions: np.ndarray,
                      waist_rotation: np.ndarray, ankle_forces: np.ndarray,
                      ankle_torques: np.ndarray, stance: int, planned_ankle: np.ndarray,
                      planned_yaw: float, threshold: float | None) -> Measurement:
    """:func:`measure` through the kernels (``compiled``: from :func:`_load_kernels`)."""
    (legs_kernel, plan_frame_kernel, masses_zmp_kernel), legs, indices, hips, offsets, \
        torso_offset, sensor = compiled
    q = np.ascontiguousarray(joint_positions, dtype=float)
    Rw = np.ascontiguousarray(waist_rotation, dtype=float)
    fk_ankles, fk_feet, ankles, feet, fts = legs_kernel(q, Rw, legs, indices)
    for i, leg in enumerate(kin.legs):  # what leg_fk would give the stabilizers
        keep_fk(leg, q[leg.indices].tobytes(), fk_ankles[i], fk_feet[i])
    # the headings' arctan2 between the kernels, as in numpy_measure
    frame = PlanFrame.at_support(planned_ankle, planned_yaw, ankles[stance], feet[stance])
    waist, waist_rot, plan_ankles, plan_feet, plan_hips, plan_fts = plan_frame_kernel(
        frame.anchor, np.ascontiguousarray(frame.target), frame._turn, Rw, ankles, feet, fts,
        hips)
    waist_yaw = yaw_of(waist_rot)
    foot_yaws = np.arctan2(plan_feet[:, 1, 0], plan_feet[:, 0, 0])
    masses, zmp = masses_zmp_kernel(
        plan_ankles, plan_hips, foot_yaws, offsets, waist, waist_yaw, torso_offset,
        np.ascontiguousarray(ankle_forces, dtype=float),
        np.ascontiguousarray(ankle_torques, dtype=float), plan_fts, plan_feet,
        sensor[0] if threshold is None else float(threshold), sensor[1])
    return Measurement(waist=waist, waist_yaw=waist_yaw, waist_rotation=waist_rot,
                       ankles=plan_ankles, foot_yaws=foot_yaws, masses=masses, zmp=zmp[:2],
                       frame=frame)


def numpy_measure(kin: RobotKinematics, mass_map: MassMap, joint_positions: np.ndarray,
                  waist_rotation: np.ndarray, ankle_forces: np.ndarray,
                  ankle_torques: np.ndarray, stance: int, planned_ankle: np.ndarray,
                  planned_yaw: float, threshold: float | None = None) -> Measurement:
    """:func:`measure` with numpy, the reference."""
    Rw = np.asarray(waist_rotation, dtype=float)
    q = np.asarray(joint_positions, dtype=float)
    ankles, feet, fts = np.zeros((2, 3)), np.zeros((2, 3, 3)), np.zeros((2, 3))
    for i, leg in enumerate(kin.legs):
        ankle, R_foot = leg_fk(leg, q[leg.indices])
        ankles[i], feet[i] = Rw @ ankle, Rw @ R_foot
        fts[i] = ankles[i] - feet[i][:, 2] * leg.ankle_to_ft
    frame = PlanFrame.at_support(planned_ankle, planned_yaw, ankles[stance], feet[stance])
    g = mass_map.geometry
    waist = frame.point(np.zeros(3))
    waist_rotation = frame.rotation(Rw)
    waist_yaw = yaw_of(waist_rotation)
    plan_ankles = frame.point(ankles)
    plan_feet = frame.rotation(feet)
    foot_yaws = np.arctan2(plan_feet[:, 1, 0], plan_feet[:, 0, 0])  # yaw_of of each
    hips = frame.point(g.hips @ Rw.T)
    legs = mass_map.leg_masses(plan_ankles, hips, foot_yaws)
    torso = waist[:2] + rotate(waist_yaw, mass_map.torso_offset)
    zmp = zmp_from_wrenches(
        ankle_forces, ankle_torques, frame.point(fts), plan_feet,
        threshold=kin.contact_threshold if threshold is None else threshold,
        height=kin.ft_height)
    return Measurement(waist=waist, waist_yaw=waist_yaw, waist_rotation=waist_rotation,
                       ankles=plan_ankles,
                       foot_yaws=foot_yaws, masses=np.array([legs[0], torso, legs[1]]),
                       zmp=zmp[:2], frame=frame)


def _load_kernels(kin: RobotKinematics, mass_map: MassMap) -> tuple:
    """The compiled measurement and the robot's arrays it takes (importing it
    compiles it): the legs table, the joint indices, the hips (2, 3), the leg
    masses' offsets (2, 2), the torso mass's offset (2,) and the F/T's contact
    threshold and height."""
    from walking.robot.kernel_ops import leg_table
    from walking.robot.measure_kernel import legs_kernel, masses_zmp_kernel, plan_frame_kernel
    g = mass_map.geometry
    return ((legs_kernel, plan_frame_kernel, masses_zmp_kernel), *leg_table(kin.legs),
            *(np.ascontiguousarray(a, dtype=float)
              for a in (g.hips, g.leg_com_offsets, mass_map.torso_offset)),
            np.array([kin.contact_threshold, kin.ft_height], dtype=float))


#: Random measurements on which the compiled one must equal the numpy one.
CHECK_MEASUREMENTS = 300


def _same_as_numpy(kin: RobotKinematics, mass_map: MassMap, compiled: tuple) -> bool:
    """Whether the compiled measurement gives :func:`numpy_measure`'s, and
    :func:`leg_fk`'s, to the last bit on :data:`CHECK_MEASUREMENTS` random ones
    (joints about the standing pose, any attitude and support, feet loaded and in
    the air)."""
    rng = np.random.default_rng(17)
    stand = standing_pose(kin)
    for n in range(CHECK_MEASUREMENTS):
        q = stand + rng.normal(0.0, 0.3, stand.shape)
        quat = rng.normal(0.0, 1.0, 4)
        Rw = quat_to_matrix(quat)
        forces = rng.normal(0.0, 50.0, (2, 3))
        forces[:, 2] = rng.uniform(-300.0, 20.0, 2)
        planned_ankle = rng.normal(0.0, 1.0, 3)
        planned_ankle.setflags(write=n % 3 == 0)  # mostly read-only, as a rig's is
        args = (q, Rw, forces, rng.normal(0.0, 5.0, (2, 3)), n % 2, planned_ankle,
                float(rng.uniform(-np.pi, np.pi)))
        fk = [leg_fk(leg, q[leg.indices]) for leg in kin.legs]  # numpy: new joints
        expected = numpy_measure(kin, mass_map, *args)
        got = _compiled_measure(compiled, kin, *args, None)
        kept = [leg_fk(leg, q[leg.indices]) for leg in kin.legs]  # the kernel's
        if not (_same_bits(expected, got) and all(
                a.tobytes() == b.tobytes() for pair in zip(fk, kept, strict=True)
                for a, b in zip(*pair, strict=True))):
            return False
    return True


def _same_bits(a: Measurement, b: Measurement) -> bool:
    """Whether two measurements are equal to the last bit (NaN included)."""
    fields = ("waist", "waist_yaw", "waist_rotation", "ankles", "foot_yaws", "masses", "zmp")
    return all(np.asarray(getattr(a, f)).tobytes() == np.asarray(getattr(b, f)).tobytes()
               for f in fields) and all(
        np.asarray(getattr(a.frame, f)).tobytes() == np.asarray(getattr(b.frame, f)).tobytes()
        for f in ("anchor", "target", "yaw"))


#: The measurement's choice of path per robot (:mod:`walking.robot.compiled`).
MEASURE_STAGE = CompiledStage("measurement", _load_kernels, _same_as_numpy)
