"""Where the models' masses sit on the humanoid, from the compiled model's figures.

The planner's footsteps are **sole centres** (the ZMP reference sits there); the IK
needs **ankles**. Every model's masses are parts of the built robot at their own
centres of mass, placed by one rule (:class:`MassMap`): the three-mass model's leg
masses are the legs' COMs, which with the knee bent lie a constant offset ahead of
the midpoint of ankle and hip joint centre (3.4 cm on COMAN), its torso mass a
constant offset from the waist origin; the LIPM's one mass is the whole robot's
COM, also a constant offset from the waist origin in the standing pose (1.9 cm
ahead on COMAN). The models differ in how many masses they have, not in how
those masses are placed.

Every figure is an argument (the harness takes them from ``robot_summary`` of the
compiled model and from the leg kinematics); nothing is typed in.
"""

from dataclasses import dataclass

import numpy as np

from walking.planar import rotate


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

    def ankles_of_soles(self, soles: np.ndarray, yaws: np.ndarray,
                        cos_sin: tuple | None = None) -> np.ndarray:
        """Ankle centres (..., 2, 3) for sole centres (..., 2, 3) and foot yaws (..., 2)
        (``cos_sin``: their cosines and sines, where the caller has them)."""
        ankles = np.array(soles, dtype=float)
        ankles[..., :2] -= rotate(yaws, self.sole_offsets, cos_sin)
        ankles[..., 2] += self.ankle_height
        return ankles

    def soles_of_ankles(self, ankles: np.ndarray, yaws: np.ndarray) -> np.ndarray:
        """Sole centres (..., 2, 2) (horizontal) for ankle centres (..., 2, >=2) and
        foot yaws (..., 2): :meth:`ankles_of_soles` undone, for level feet."""
        return np.asarray(ankles, dtype=float)[..., :2] + rotate(yaws, self.sole_offsets)

    def com(self, legs: np.ndarray, waist: np.ndarray, waist_yaw: float) -> np.ndarray:
        """The whole robot's horizontal COM (2,) [m] from its legs' COMs (2, 2) [m]
        (:meth:`MassMap.leg_masses`) and the waist origin (>=2,) [m] and heading
        [rad] in the same frame: the three parts' mass-weighted mean, whichever
        model is controlled."""
        torso = np.asarray(waist, dtype=float)[:2] + rotate(waist_yaw, self.torso_com_offset)
        total = float(self.leg_masses.sum()) + self.torso_mass
        return (self.leg_masses @ np.asarray(legs, dtype=float)[:, :2]
                + self.torso_mass * torso) / total


@dataclass(frozen=True)
class MassMap:
    """Where one model's masses are on the robot: one rule for every model.

    Each model's mass is a part of the built robot at its own centre of mass: the
    LIPM's one mass is the whole robot's COM; the three-mass model's are the legs'
    and the torso's (the robot without its legs). In the standing pose each sits
    a constant offset from the waist origin (the torso) or from the midpoint of
    its ankle and hip (a leg), as ``robot_summary`` measures them.

    Attributes:
        geometry: The robot's figures.
        torso_offset: The model's torso mass (three-mass) or COM (LIPM) from the
            waist origin, in the waist's heading frame, (2,) [m]: the waist
            target is that mass's trajectory minus this offset.
    """

    geometry: BodyGeometry
    torso_offset: np.ndarray

    @classmethod
    def three_mass(cls, geometry: BodyGeometry) -> "MassMap":
        """The three-mass model's map: legs at their COMs, torso at its COM."""
        return cls(geometry, np.asarray(geometry.torso_com_offset, dtype=float))

    @classmethod
    def lipm(cls, geometry: BodyGeometry, com_offset: np.ndarray) -> "MassMap":
        """The LIPM's map: its one mass at the robot's COM, ``com_offset`` (2,) [m]
        from the waist origin in the standing pose."""
        return cls(geometry, np.asarray(com_offset, dtype=float))

    def leg_masses(self, ankles: np.ndarray, hips: np.ndarray, foot_yaws: np.ndarray
                   ) -> np.ndarray:
        """Leg-mass positions (..., 2, 2) from ankle and hip centres (..., 2, >=2)
        and foot yaws (..., 2), in any common frame."""
        mid = 0.5 * (np.asarray(ankles)[..., :2] + np.asarray(hips)[..., :2])
        return mid + rotate(foot_yaws, self.geometry.leg_com_offsets)
