"""The three-mass model on a robot whose legs are kinematic chains (eq. 5 with its legs bound).

The paper's eq. (5) drives each of its three masses with a jerk of its own. On a
robot a leg's mass is no actuator: it sits midway between its ankle and its hip
joint centre (Sect. 4.3), plus a constant offset to the leg's centre of mass
(COMAN's bent knee puts it ahead of that midpoint), and the hip moves with the
torso:

    c_l = (a_l + h_l) / 2 + R(yaw_l) l_l,     h_l = c_t - R(psi) t + R(psi) h0_l,

with ``a_l`` the ankle, ``yaw_l`` the foot's heading, ``c_t`` the torso mass,
``t`` its offset from the waist and ``h0_l`` the hip centre in the waist frame,
``psi`` the waist's heading. So ``c_l = c_t / 2 + e_l`` with ``e_l`` known from the
feet and the headings alone, and the ZMP of eq. (4) splits into a part linear in
the torso and a known part from the feet:

    p = a c_t - b c_t'' + o,     a = (m_t + (m_1 + m_2) / 2) / M,
    b = (m_t z_t + (m_1 z_1 + m_2 z_2) / 2) / (M g),
    o = sum_l m_l (e_l - z_l e_l'' / g) / M.

The torso is the model's one state (position, velocity, acceleration, jerk
input); the legs enter as known inputs through ``o``. Moving a foot by ``d`` moves
its leg's mass by ``d / 2``: :meth:`BoundThreeMass.foot_gain` is what that does to
the ZMP. Both planes are identical and independent, as in eq. (5).
"""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from walking.exceptions import ModelDefinitionError, check_positive
from walking.models.linear_model import DiscreteModel, discretize_zoh, triple_integrators
from walking.models.zmp import GRAVITY
from walking.planar import rotate


def second_difference(values: np.ndarray, dt: float) -> np.ndarray:
    """Central second differences along axis 0 of samples ``dt`` apart, (N-2, ...),
    the second derivative to O(dt^2) (exact for polynomials of degree three)."""
    v = np.asarray(values, dtype=float)
    return (v[2:] - 2.0 * v[1:-1] + v[:-2]) / dt**2


@dataclass(frozen=True)
class LegBinding:
    """Where a robot's leg and torso masses sit; per-leg arrays are (left, right).

    Attributes:
        leg_masses: Mass of each leg [kg], (2,).
        leg_heights: Height of each leg's COM above the soles [m], (2,).
        torso_mass: Mass of the rest of the robot [kg].
        torso_height: Height of its COM [m].
        leg_com_offsets: Each leg's COM from the midpoint of its ankle and hip
            centre, in its foot's heading frame, (2, 2) [m].
        hips: Hip joint centres in the waist frame (x, y), (2, 2) [m].
        torso_offset: The torso mass from the waist origin, in the waist's heading
            frame, (2,) [m].
        sole_offsets: Each sole's centre (where footsteps are planned) from its
            ankle, in its foot's frame, (2, 2) [m].
        g: Gravity [m/s^2].
    """

    leg_masses: np.ndarray
    leg_heights: np.ndarray
    torso_mass: float
    torso_height: float
    leg_com_offsets: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    hips: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    torso_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))
    sole_offsets: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    g: float = GRAVITY

    def __post_init__(self) -> None:
        check_positive(torso_mass=self.torso_mass, torso_height=self.torso_height, g=self.g,
                       **{f"leg_mass_{k}": float(m) for k, m in enumerate(self.leg_masses)},
                       **{f"leg_height_{k}": float(z) for k, z in enumerate(self.leg_heights)})
        if np.shape(self.leg_masses) != (2,) or np.shape(self.leg_heights) != (2,):
            raise ModelDefinitionError("a robot has two legs: leg_masses and leg_heights "
                                       "must have shape (2,)")

    @property
    def total_mass(self) -> float:
        """M [kg]."""
        return float(self.torso_mass + np.sum(self.leg_masses))


@dataclass(frozen=True)
class BoundThreeMass:
    """The torso as the one state, the legs bound to the feet (see the module docstring).

    State ``[c_t, c_t', c_t'']``, input the torso's jerk, output the ZMP of eq. (4)
    less the known part ``o`` of the legs, which the controller adds back.
    """

    binding: LegBinding

    state_dim: int = field(default=3, init=False)
    input_dim: int = field(default=1, init=False)
    output_names: tuple[str, ...] = field(default=("zmp",), init=False)
    mass_names: tuple[str, ...] = field(default=("torso",), init=False)
    torso_index: int = field(default=0, init=False)
    leg_indices: tuple[int, int] | None = field(default=None, init=False)

    @property
    def masses(self) -> np.ndarray:
        """(left leg, torso, right leg) [kg]."""
        b = self.binding
        return np.array([b.leg_masses[0], b.torso_mass, b.leg_masses[1]])

    @property
    def heights(self) -> np.ndarray:
        """(left leg, torso, right leg) [m]."""
        b = self.binding
        return np.array([b.leg_heights[0], b.torso_height, b.leg_heights[1]])

    @property
    def zmp_row(self) -> tuple[float, float]:
        """``(a, b)`` of ``p = a c_t - b c_t'' + o``."""
        bd, M = self.binding, self.binding.total_mass
        a = (bd.torso_mass + 0.5 * np.sum(bd.leg_masses)) / M
        b = (bd.torso_mass * bd.torso_height
             + 0.5 * bd.leg_masses @ bd.leg_heights) / (M * bd.g)
        return float(a), float(b)

    @property
    def A(self) -> np.ndarray:
        """Continuous state matrix, (3, 3)."""
        return triple_integrators(1)[0]

    @property
    def B(self) -> np.ndarray:
        """Continuous input matrix, (3, 1)."""
        return triple_integrators(1)[1]

    @property
    def C(self) -> np.ndarray:
        """Output matrix, (1, 3): the ZMP less the legs' known part."""
        a, b = self.zmp_row
        return np.array([[a, 0.0, -b]])

    def discretize(self, dt: float) -> DiscreteModel:
        """Exact zero-order-hold discretization over ``dt`` [s]."""
        return discretize_zoh(self.A, self.B, self.C, dt)

    def swap_legs(self) -> np.ndarray:
        """Identity, (3, 3): the state holds no leg."""
        return np.eye(3)

    def known_legs(self, soles: np.ndarray, foot_yaws: np.ndarray,
                   waist_yaw: np.ndarray) -> np.ndarray:
        """``e_l`` of ``c_l = c_t / 2 + e_l``, (N, 2, 2) [m].

        Args:
            soles: Sole centres (x, y) of both feet, (N, 2, 2) [m].
            foot_yaws: Foot headings, (N, 2) [rad].
            waist_yaw: Waist heading, (N,) [rad].
        """
        b = self.binding
        yaws = np.asarray(foot_yaws, dtype=float)
        psi = np.asarray(waist_yaw, dtype=float)[:, None]
        ankles = np.asarray(soles, dtype=float) - rotate(yaws, b.sole_offsets)
        hip = rotate(psi, b.hips) - rotate(psi, b.torso_offset[None])  # (N, 2, 2)
        return 0.5 * (ankles + hip) + rotate(yaws, b.leg_com_offsets)

    def legs(self, torso: np.ndarray, known: np.ndarray) -> np.ndarray:
        """Leg-mass positions (N, 2, 2) for torso positions (N, 2) and ``e`` (N, 2, 2)."""
        return 0.5 * np.asarray(torso)[:, None, :] + known

    def zmp_offset(self, known: np.ndarray, known_acc: np.ndarray) -> np.ndarray:
        """The legs' known part ``o`` of the ZMP, (N, 2) [m], from ``e`` and ``e''``."""
        w0, w1, wa0, wa1 = self._zmp_weights
        # np.einsum("l,nlp->np", w, e), as einsum sums: onto zero, leg by leg
        return (((0.0 + w0 * known[:, 0]) + w1 * known[:, 1])
                - ((0.0 + wa0 * known_acc[:, 0]) + wa1 * known_acc[:, 1]))

    @cached_property
    def _zmp_weights(self) -> tuple[float, float, float, float]:
        """Each leg's weight in ``o``, of ``e`` then of ``e''`` [1, s^2] (computed once)."""
        b = self.binding
        w = b.leg_masses / b.total_mass
        wa = w * b.leg_heights / b.g
        return float(w[0]), float(w[1]), float(wa[0]), float(wa[1])

    def foot_gain(self, leg: int) -> tuple[float, float]:
        """``(k, k_a)``: a foot displaced by ``d`` moves the ZMP by ``k d - k_a d''``."""
        b = self.binding
        k = 0.5 * b.leg_masses[leg] / b.total_mass
        return float(k), float(k * b.leg_heights[leg] / b.g)
