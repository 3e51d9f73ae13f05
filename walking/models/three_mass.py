"""The three-mass model of Sect. 5.2, eq. (5), one plane at a time."""

from dataclasses import dataclass, field

import numpy as np

from walking.exceptions import check_positive
from walking.models.linear_model import (
    DiscreteModel,
    discretize_zoh,
    triple_integrators,
)
from walking.models.zmp import GRAVITY


@dataclass(frozen=True)
class ThreeMassModel:
    """Stance leg, torso and swing leg as point masses at constant heights.

    State ``x = [c1, c1', c1'', c2, c2', c2'', c3, c3', c3'']`` (1 = stance leg,
    2 = torso, 3 = swing leg), input the three jerks, outputs ``y = [c1, c3, p]``
    with ``p = sum (m_i / M) c_i - sum (m_i z_i / (M g)) c_i''``. Defaults are the
    paper's Table 1 (heights ``l_st``, ``l_t``, ``l_sw`` read as mass heights).

    The masses are labelled by role: at every touchdown the legs swap roles, and
    whoever holds a state in this labelling permutes it with :meth:`swap_legs`.
    """

    m_stance: float = 15.0  # [kg]
    m_torso: float = 50.0  # [kg]
    m_swing: float = 15.0  # [kg]
    z_stance: float = 0.5  # [m]
    z_torso: float = 1.2  # [m]
    z_swing: float = 0.5  # [m]
    g: float = GRAVITY  # [m/s^2]

    state_dim: int = field(default=9, init=False)
    input_dim: int = field(default=3, init=False)
    output_names: tuple[str, ...] = field(default=("stance", "swing", "zmp"), init=False)
    mass_names: tuple[str, ...] = field(default=("stance", "torso", "swing"), init=False)
    torso_index: int = field(default=1, init=False)
    leg_indices: tuple[int, int] | None = field(default=(0, 2), init=False)

    def __post_init__(self) -> None:
        check_positive(
            m_stance=self.m_stance,
            m_torso=self.m_torso,
            m_swing=self.m_swing,
            z_stance=self.z_stance,
            z_torso=self.z_torso,
            z_swing=self.z_swing,
            g=self.g,
        )

    @property
    def masses(self) -> np.ndarray:
        """Masses (stance, torso, swing), of shape (3,) [kg]."""
        return np.array([self.m_stance, self.m_torso, self.m_swing])

    @property
    def heights(self) -> np.ndarray:
        """Heights (stance, torso, swing), of shape (3,) [m]."""
        return np.array([self.z_stance, self.z_torso, self.z_swing])

    @property
    def total_mass(self) -> float:
        """M [kg]."""
        return float(self.masses.sum())

    @property
    def A(self) -> np.ndarray:
        """Continuous state matrix, of shape (9, 9): three triple integrators."""
        return triple_integrators(3)[0]

    @property
    def B(self) -> np.ndarray:
        """Continuous input matrix, of shape (9, 3): each jerk on its acceleration."""
        return triple_integrators(3)[1]

    @property
    def C(self) -> np.ndarray:
        """Output matrix, of shape (3, 9): stance position, swing position, ZMP."""
        m, z = self.masses, self.heights
        M = self.total_mass
        C = np.zeros((3, 9))
        C[0, 0] = 1.0
        C[1, 6] = 1.0
        C[2, 0::3] = m / M
        C[2, 2::3] = -m * z / (M * self.g)
        return C

    def discretize(self, dt: float) -> DiscreteModel:
        """Exact zero-order-hold discretization over ``dt`` [s], eq. (6)."""
        return discretize_zoh(self.A, self.B, self.C, dt)

    def swap_legs(self) -> np.ndarray:
        """Permutation, of shape (9, 9), that exchanges the stance and swing blocks."""
        order = [6, 7, 8, 3, 4, 5, 0, 1, 2]
        return np.eye(9)[order]
