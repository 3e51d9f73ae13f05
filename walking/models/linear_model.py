"""The interface shared by the three-mass model and the LIPM, and their discretization.

Both models are chains of integrators driven by jerk, so the continuous system
matrix is nilpotent and the zero-order-hold discretization of eq. (6) is an exact
finite series; no matrix exponential is needed.
"""

from dataclasses import dataclass
from math import factorial
from typing import Any, Protocol

import numpy as np

from walking.exceptions import ModelDefinitionError


@dataclass(frozen=True)
class DiscreteModel:
    """``x(k+1) = A_d x(k) + B_d u(k)``, ``y(k) = C_d x(k)``, eq. (6), one plane.

    Attributes:
        A_d: State transition, of shape (n, n).
        B_d: Input matrix, of shape (n, m).
        C_d: Output matrix, of shape (p, n).
        dt: Sampling period [s].
    """

    A_d: np.ndarray
    B_d: np.ndarray
    C_d: np.ndarray
    dt: float


class LinearModel(Protocol):
    """A linear, jerk-driven model of one plane of the robot (Sect. 5).

    Attributes:
        state_dim: n, the state size (three per mass: position, velocity,
            acceleration).
        input_dim: m, one jerk per mass.
        output_names: Names of the rows of ``C``; ``"zmp"`` is always one.
        mass_names: Names of the masses, in state order.
        masses: Masses, of shape (n_masses,) [kg].
        heights: Constant heights of the masses, of shape (n_masses,) [m].
        torso_index: Index of the mass whose trajectory becomes the hip target.
        leg_indices: Indices of the (stance, swing) leg masses, or None.
    """

    state_dim: int
    input_dim: int
    output_names: tuple[str, ...]
    mass_names: tuple[str, ...]
    masses: np.ndarray
    heights: np.ndarray
    torso_index: int
    leg_indices: tuple[int, int] | None

    @property
    def A(self) -> np.ndarray: ...  # noqa: D102  (n, n)

    @property
    def B(self) -> np.ndarray: ...  # noqa: D102  (n, m)

    @property
    def C(self) -> np.ndarray: ...  # noqa: D102  (p, n)

    def discretize(self, dt: float) -> DiscreteModel: ...  # noqa: D102


def triple_integrators(n_masses: int) -> tuple[np.ndarray, np.ndarray]:
    """Continuous ``A`` (3n, 3n) and ``B`` (3n, n) of n independent jerk-driven masses."""
    chain = np.diag([1.0, 1.0], k=1)  # d/dt [c, c', c''] = [c', c'', 0]
    A = np.kron(np.eye(n_masses), chain)
    B = np.kron(np.eye(n_masses), np.array([[0.0], [0.0], [1.0]]))
    return A, B


def discretize_zoh(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, dt: float
) -> DiscreteModel:
    """Exact zero-order-hold discretization of a system with nilpotent ``A``.

    ``[[A_d, B_d], [0, I]] = expm([[A, B], [0, 0]] dt)``; for nilpotent ``A`` the
    series terminates, so the sum is exact.

    Args:
        A: Continuous state matrix, of shape (n, n), nilpotent.
        B: Continuous input matrix, of shape (n, m).
        C: Output matrix, of shape (p, n).
        dt: Sampling period [s], positive.

    Raises:
        ModelDefinitionError: If ``dt`` is not positive or ``A`` is not nilpotent.
    """
    if not dt > 0:
        raise ModelDefinitionError(f"sampling period must be positive, got {dt}")
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    Md = np.zeros_like(M)
    power = np.eye(n + m)
    for k in range(n + m + 1):
        Md += power * dt**k / factorial(k)
        power = power @ M
        if not power.any():
            break
    else:
        raise ModelDefinitionError("A must be nilpotent (a chain of integrators)")
    return DiscreteModel(A_d=Md[:n, :n], B_d=Md[:n, n:], C_d=np.array(C), dt=dt)


def by_stance(stance: int, first: Any, second: Any) -> tuple[Any, Any]:
    """A pair reordered between (left, right) and (stance, swing), the two orders of
    the legs: as it is when the left foot (``stance`` 0) supports, swapped when the
    right one (1) does. The map is its own inverse: it turns either into the other."""
    return (first, second) if stance == 0 else (second, first)


def left_torso_right_jerks(model: LinearModel, first_input: np.ndarray, stance: int
                           ) -> np.ndarray:
    """A model's first jerks (2, n_masses), both planes, as the plants' (left, torso,
    right) (2, 3); zero for the masses it lacks (the LIPM's legs). ``stance``: the
    support foot (0 left, 1 right), which tells the model's (stance, swing) legs
    apart."""
    jerks = np.zeros((2, 3))
    jerks[:, 1] = first_input[:, model.torso_index]
    if model.leg_indices is not None:
        left, right = by_stance(stance, *model.leg_indices)
        jerks[:, 0], jerks[:, 2] = first_input[:, left], first_input[:, right]
    return jerks
