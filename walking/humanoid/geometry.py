"""Where the models' masses sit on the humanoid, from the compiled model's figures.

The planner's footsteps are **sole centres** (the ZMP reference sits there); the IK
needs **ankles**. The three-mass model's leg masses are the legs' centres of mass,
which with the knee bent lie a constant offset ahead of the midpoint of ankle and
hip joint centre (3.4 cm on COMAN); its torso mass lies a constant offset from the
waist origin. The LIPM's one mass is the COM, which the paper puts at the middle
of the hip, so its offset from the waist is zero: that difference is the model
difference the comparison measures, and it lives here and nowhere else.

Every figure is an argument (the harness takes them from ``robot_summary`` of the
compiled model and from the leg kinematics); nothing is typed in.
"""

from dataclasses import dataclass

import numpy as np


def rot2(yaw) -> np.ndarray:
    """Planar rotation matrices for yaw angles of shape (...), shape (..., 2, 2)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def rotate(yaw, v: np.ndarray) -> np.ndarray:
    """Rotate planar vectors ``v`` (..., 2) by ``yaw`` (broadcast, [rad])."""
    c, s = np.cos(yaw), np.sin(yaw)
    v = np.asarray(v, dtype=float)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], -1)


def mean_yaw(yaws: np.ndarray) -> np.ndarray:
    """Circular mean of the last axis of ``yaws`` [rad]."""
    return np.arctan2(np.sin(yaws).sum(-1), np.cos(yaws).sum(-1))


def wrap(angle):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class BodyGeometry:
    """The robot's figures the humanoid glue needs; per-side arrays are (left, right).

    Attributes:
        sole_offsets: Sole centre from the ankle in each foot frame, (2, 2) [m].
        ankle_height: Ankle centre above the sole [m].
        waist_height: Waist origin above the soles while walking [m].
        hips: Hip joint centres in the waist frame, (2, 3) [m].
        leg_com_offsets: Each leg's COM from the midpoint of its ankle and hip
            centres, in the leg's (foot's) heading frame, (2, 2) [m].
        torso_com_offset: Torso COM (the robot without the legs) from the waist
            origin, in the waist's heading frame, (2,) [m].
        leg_masses: Mass of each leg [kg], (2,).
        torso_mass: Mass of the rest of the robot [kg].
    """

    sole_offsets: np.ndarray
    ankle_height: float
    waist_height: float
    hips: np.ndarray
    leg_com_offsets: np.ndarray
    torso_com_offset: np.ndarray
    leg_masses: np.ndarray
    torso_mass: float

    def ankles_of_soles(self, soles: np.ndarray, yaws: np.ndarray) -> np.ndarray:
        """Ankle centres (..., 2, 3) for sole centres (..., 2, 3) and foot yaws (..., 2)."""
        ankles = np.array(soles, dtype=float)
        ankles[..., :2] -= rotate(yaws, self.sole_offsets)
        ankles[..., 2] += self.ankle_height
        return ankles


@dataclass(frozen=True)
class MassMap:
    """Where one model's masses are on the robot.

    Attributes:
        geometry: The robot's figures.
        torso_offset: The model's torso mass (three-mass) or COM (LIPM) from the
            waist origin, in the waist's heading frame, (2,) [m]: the waist
            target is that mass's trajectory minus this offset.
        hip_shift: Where the waist stands relative to the plan's hip reference in
            static balance, in the waist's heading frame, (2,) [m]; the leg-mass
            references use it (three-mass model only).
    """

    geometry: BodyGeometry
    torso_offset: np.ndarray
    hip_shift: np.ndarray

    @classmethod
    def three_mass(cls, geometry: BodyGeometry) -> "MassMap":
        """The three-mass model's map: legs at their COMs, torso at its COM.

        The hip shift ``c`` puts the model's static ZMP at the plan's hip when the
        plan's hip is the middle of the sole centres: with the waist at ``h + c``,
        ``m_t (c + t) + m_l c - m_l mean(s) + m_l sum(l) = 0`` (t torso offset,
        s sole offsets, l leg-COM offsets, m_l one leg's mass).
        """
        g = geometry
        m_l, m_t = float(np.mean(g.leg_masses)), g.torso_mass
        c = (m_l * g.sole_offsets.mean(0) - m_t * g.torso_com_offset
             - m_l * g.leg_com_offsets.sum(0)) / (m_t + m_l)
        return cls(g, np.asarray(g.torso_com_offset, dtype=float), c)

    @classmethod
    def lipm(cls, geometry: BodyGeometry) -> "MassMap":
        """The LIPM baseline's map: the COM at the middle of the hip (the paper's
        assumption), so the COM trajectory is the waist trajectory."""
        return cls(geometry, np.zeros(2), np.zeros(2))

    def leg_masses(self, ankles: np.ndarray, hips: np.ndarray, foot_yaws: np.ndarray
                   ) -> np.ndarray:
        """Leg-mass positions (..., 2, 2) from ankle and hip centres (..., 2, >=2)
        and foot yaws (..., 2), in any common frame."""
        mid = 0.5 * (np.asarray(ankles)[..., :2] + np.asarray(hips)[..., :2])
        return mid + rotate(foot_yaws, self.geometry.leg_com_offsets)

    def hip_centres(self, waist: np.ndarray, waist_yaw) -> np.ndarray:
        """Hip joint centres (..., 2, 2) for waist positions (..., >=2) and yaws (...)."""
        w = np.asarray(waist)[..., None, :2]
        return w + rotate(np.asarray(waist_yaw)[..., None], self.geometry.hips[:, :2])
