"""The linear inverted pendulum with jerk input: the baseline of Sect. 8.

One mass at the COM height, state ``[c, c', c'']``, output ``p = c - (z_c / g) c''``
(Kajita 2003; Wieber 2006). The paper's assumption that the COM sits at the middle
of the hip makes its mass trajectory the hip trajectory.
"""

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
class LipmModel:
    """Cart-table / LIPM model of one plane.

    Attributes:
        mass: Total mass [kg] (it cancels in the ZMP but is kept for pushes).
        com_height: Constant COM height z_c [m].
        g: Gravity [m/s^2].
    """

    mass: float = 80.0  # [kg]
    com_height: float = 0.9375  # [m], the mass-weighted height of Table 1
    g: float = GRAVITY  # [m/s^2]

    state_dim: int = field(default=3, init=False)
    input_dim: int = field(default=1, init=False)
    output_names: tuple[str, ...] = field(default=("zmp",), init=False)
    mass_names: tuple[str, ...] = field(default=("com",), init=False)
    torso_index: int = field(default=0, init=False)
    leg_indices: tuple[int, int] | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        check_positive(mass=self.mass, com_height=self.com_height, g=self.g)

    @classmethod
    def matching(cls, masses: np.ndarray, heights: np.ndarray, g: float = GRAVITY) -> "LipmModel":
        """The LIPM with the same total mass and COM height as a set of masses."""
        m = np.asarray(masses, dtype=float)
        return cls(mass=float(m.sum()), com_height=float(m @ heights / m.sum()), g=g)

    @property
    def masses(self) -> np.ndarray:
        """The single mass, of shape (1,) [kg]."""
        return np.array([self.mass])

    @property
    def heights(self) -> np.ndarray:
        """The COM height, of shape (1,) [m]."""
        return np.array([self.com_height])

    @property
    def omega(self) -> float:
        """Natural frequency sqrt(g / z_c) [1/s]."""
        return float(np.sqrt(self.g / self.com_height))

    @property
    def A(self) -> np.ndarray:
        """Continuous state matrix, of shape (3, 3)."""
        return triple_integrators(1)[0]

    @property
    def B(self) -> np.ndarray:
        """Continuous input matrix, of shape (3, 1)."""
        return triple_integrators(1)[1]

    @property
    def C(self) -> np.ndarray:
        """Output matrix, of shape (1, 3): the ZMP."""
        return np.array([[1.0, 0.0, -self.com_height / self.g]])

    def discretize(self, dt: float) -> DiscreteModel:
        """Exact zero-order-hold discretization over ``dt`` [s]."""
        return discretize_zoh(self.A, self.B, self.C, dt)

    def swap_legs(self) -> np.ndarray:
        """Identity, of shape (3, 3): the LIPM has no legs to relabel."""
        return np.eye(3)
