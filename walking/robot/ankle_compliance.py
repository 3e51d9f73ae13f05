"""Foot damping control: the ankles yield to the torques the ankle F/T sensors measure.

After Kajita et al. 2010 ("Biped walking stabilization based on linear inverted
pendulum tracking", foot damping control). The position-controlled ankle is stiff:
a sole that lands across a tile edge, supported on part of its area only, rolls
over that edge and takes the leg and the body with it. Here each loaded foot's
ankle roll and pitch targets get offsets that integrate the error between the
ground reaction torque the F/T sensor measures and the torque the plan wants, both
about the foot's planned centre of pressure, so the ankle gives way (the foot turns
to meet the ground) instead of the body turning about the edge:

    offset_dot = (tau_measured - tau_desired) / D - offset / T

per axis (roll about the foot's x, pitch about its y), with ``T`` the contact leak
(or a faster one for a foot in the air, whose offsets go back to zero before it
lands), the offsets clipped to ``max_rad``. Torques about the planned centre of
pressure are ``Fz (py - py_d)`` (roll) and ``-Fz (px - px_d)`` (pitch): a centre
of pressure behind the planned one turns the toes down (more ankle pitch), one to
the left of it turns the sole to the right (more ankle roll). The offsets are
rotations about the foot's +x and +y; the ankle roll and pitch joints' axes are
those, either way round (``walking.robot.kinematics`` checks it), and
``RobotKinematics.ankle_joints`` gives the joints and the signs that turn the
offsets into their targets.

Proprioception only: F/T readings and the plan; nothing of the terrain. numpy only.

Conventions (``walking.robot.sensors``): the raw F/T readings (per foot, in the
F/T site frame, about the site, which lies ``height`` above the sole, under the
ankle) are minus the ground wrench.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ComplianceGains:
    """Gains of the foot damping law (shared by every model).

    Attributes:
        damping_nms: ``D`` [N m s/rad]: the offset rate per N m of torque error.
        leak_s: ``T`` in contact [s]: the offsets' return to zero.
        air_leak_s: ``T`` for a foot in the air [s].
        contact_n: Normal force above which a foot counts as loaded [N].
        max_rad: Clip of each offset [rad].
    """

    damping_nms: float = 120.0
    leak_s: float = 5.0
    air_leak_s: float = 0.05
    contact_n: float = 30.0
    max_rad: float = 0.1


def torque_errors(forces: np.ndarray, torques: np.ndarray, points: np.ndarray,
                  height: float) -> tuple[np.ndarray, np.ndarray]:
    """Ground reaction torque about the desired centres of pressure, per foot.

    Args:
        forces: Raw force readings (2, 3) [N], in each F/T site frame.
        torques: Raw torque readings (2, 3) [N m], about each site.
        points: Desired centres of pressure on the sole plane (2, 2) [m], (x, y) in
            each F/T site frame.
        height: Height of the sites above the soles [m].

    Returns:
        The ground's torque (2, 2) [N m] (x, y) about each point (zero when the
        measured centre of pressure is there) and each foot's normal force (2,) [N].
    """
    f_g = -np.asarray(forces, dtype=float)
    t_g = -np.asarray(torques, dtype=float)
    z = -height
    # torque about p = (x, y, z): t_site + (site - p) x f, the x and y of np.cross's
    # products and differences, on floats
    about = [(tx - (y * fz - z * fy), ty - (z * fx - x * fz))
             for (fx, fy, fz), (tx, ty, _), (x, y) in zip(
                 f_g.tolist(), t_g.tolist(), np.asarray(points, dtype=float).tolist(),
                 strict=True)]
    return np.array(about).reshape(-1, 2), f_g[:, 2]


def planned_points(cops: np.ndarray, soles: np.ndarray, foot_yaws: np.ndarray,
                   sole_offsets: np.ndarray) -> np.ndarray:
    """The plan's centres of pressure in each foot's F/T site frame, (2, 2) [m].

    Args:
        cops: Planned centre of pressure per foot (2, 2+) [m], plan frame (e.g.
            ``PoseTargets.support_loads``).
        soles: Planned sole centres (2, 2+) [m], plan frame.
        foot_yaws: Planned foot headings (2,) [rad].
        sole_offsets: Sole centre from the ankle (the site) in each foot frame (2, 2) [m].
    """
    d = np.asarray(cops, dtype=float)[:, :2] - np.asarray(soles, dtype=float)[:, :2]
    c, s = np.cos(foot_yaws), np.sin(foot_yaws)
    local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    return local + np.asarray(sole_offsets, dtype=float)


class AnkleCompliance:
    """The ankle roll and pitch offsets of both feet, integrated each control period."""

    def __init__(self, gains: ComplianceGains, height: float):
        """
        Args:
            gains: The law's gains.
            height: Height of the F/T sites above the soles [m].
        """
        self.gains, self.height = gains, height
        self.offsets = np.zeros((2, 2))  # (left, right) x (roll, pitch) [rad]

    def update(self, forces: np.ndarray, torques: np.ndarray, points: np.ndarray,
               dt: float) -> np.ndarray:
        """Advance the offsets by ``dt`` [s] and return them, (2, 2) [rad]: per foot
        (left, right) the ankle roll (about the foot's x) and pitch (about its y)
        target offsets.

        Args:
            forces, torques: Raw F/T readings (2, 3) (see :func:`torque_errors`).
            points: Desired centres of pressure (2, 2) [m] in the site frames.
            dt: Control period [s].
        """
        g = self.gains
        error, normal = torque_errors(forces, torques, points, self.height)
        loaded = normal > g.contact_n
        rate = np.where(loaded[:, None], error / g.damping_nms, 0.0)
        leak = np.where(loaded, g.leak_s, g.air_leak_s)[:, None]
        # implicit in the leak (stable for any dt), explicit in the torque error
        self.offsets = (self.offsets + dt * rate) / (1.0 + dt / leak)
        self.offsets = np.clip(self.offsets, -g.max_rad, g.max_rad)
        return self.offsets.copy()
