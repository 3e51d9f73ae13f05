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

Proprioception only: F/T readings and the plan; nothing of the terrain. numpy, or
compiled where that is bit for bit (:data:`FOOT_DAMPING_STAGE`).

Conventions (``walking.robot.sensors``): the raw F/T readings (per foot, in the
F/T site frame, about the site, which lies ``height`` above the sole, under the
ankle) are minus the ground wrench.
"""

from dataclasses import dataclass

import numpy as np

from walking.robot.compiled import CompiledStage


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
    compiled = FOOT_DAMPING_STAGE()
    if compiled is not None:
        points_kernel, _ = compiled[0]
        return points_kernel(*(np.ascontiguousarray(a, dtype=float) for a in (
            cops, soles, foot_yaws, sole_offsets)))
    return numpy_planned_points(cops, soles, foot_yaws, sole_offsets)


def numpy_planned_points(cops: np.ndarray, soles: np.ndarray, foot_yaws: np.ndarray,
                         sole_offsets: np.ndarray) -> np.ndarray:
    """:func:`planned_points` with numpy, the reference."""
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
        compiled = FOOT_DAMPING_STAGE()
        if compiled is not None:
            _, update_kernel = compiled[0]
            self.offsets = update_kernel(
                *(np.ascontiguousarray(a, dtype=float) for a in (forces, torques, points)),
                self.offsets, float(self.height), float(g.damping_nms), float(g.leak_s),
                float(g.air_leak_s), float(g.contact_n), float(g.max_rad), float(dt))
            return self.offsets.copy()
        return self._numpy_update(forces, torques, points, dt)

    def _numpy_update(self, forces: np.ndarray, torques: np.ndarray, points: np.ndarray,
                      dt: float) -> np.ndarray:
        """:meth:`update` with numpy, the reference."""
        g = self.gains
        error, normal = torque_errors(forces, torques, points, self.height)
        loaded = normal > g.contact_n
        rate = np.where(loaded[:, None], error / g.damping_nms, 0.0)
        leak = np.where(loaded, g.leak_s, g.air_leak_s)[:, None]
        # implicit in the leak (stable for any dt), explicit in the torque error
        self.offsets = (self.offsets + dt * rate) / (1.0 + dt / leak)
        self.offsets = np.clip(self.offsets, -g.max_rad, g.max_rad)
        return self.offsets.copy()


def _load_kernels() -> tuple:
    """The compiled foot damping (importing it compiles it); the same for every robot."""
    from walking.robot.ankle_kernel import ankle_update_kernel, planned_points_kernel
    return ((planned_points_kernel, ankle_update_kernel),)


def _same_as_numpy(compiled: tuple) -> bool:
    """Whether the kernels give :func:`numpy_planned_points`' points and the numpy
    update's offsets to the last bit over 100 random runs of 20 periods (feet loaded
    and in the air, offsets clipped and free)."""
    points_kernel, update_kernel = compiled[0]
    rng = np.random.default_rng(41)
    for n in range(100):
        gains = ComplianceGains(max_rad=(0.1, 0.02)[n % 2])
        reference, kernel = AnkleCompliance(gains, 0.03), AnkleCompliance(gains, 0.03)
        for _ in range(20):
            cops, soles = rng.normal(0.0, 0.5, (2, 3)), rng.normal(0.0, 0.5, (2, 3))
            yaws, offsets = rng.uniform(-4.0, 4.0, 2), rng.normal(0.0, 0.05, (2, 2))
            points = numpy_planned_points(cops, soles, yaws, offsets)
            if points_kernel(cops, soles, yaws, offsets).tobytes() != points.tobytes():
                return False
            forces = rng.normal(0.0, 40.0, (2, 3))
            forces[:, 2] = rng.uniform(-300.0, 20.0, 2)
            torques, dt = rng.normal(0.0, 6.0, (2, 3)), float(rng.uniform(0.002, 0.05))
            expected = reference._numpy_update(forces, torques, points, dt)
            kernel.offsets = update_kernel(
                forces, torques, points, kernel.offsets, 0.03, gains.damping_nms,
                gains.leak_s, gains.air_leak_s, gains.contact_n, gains.max_rad, dt)
            if kernel.offsets.tobytes() != expected.tobytes():
                return False
    return True


#: The foot damping's choice of path (:mod:`walking.robot.compiled`).
FOOT_DAMPING_STAGE = CompiledStage("foot damping", _load_kernels, _same_as_numpy)
