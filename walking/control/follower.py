"""Jerk that makes a jerk-driven mass follow a position reference.

Used where a mass is moved kinematically rather than planned by the MPC: the legs
of the LIPM baseline on the model plant, which go where the feet and the hip put
them (on the humanoid the inverse kinematics does the same). It is the closed-form
(unconstrained) solution of a short tracking MPC on one triple integrator, built
with the same condensing code as the walking MPC.
"""

import numpy as np

from walking.control.condensed import condense
from walking.models.linear_model import discretize_zoh, triple_integrators


class ReferenceFollower:
    """Linear tracking law ``u = K_x x + K_r r`` for any number of masses."""

    def __init__(self, dt: float, horizon: int = 20, jerk_weight: float = 1e-10):
        """Precompute the gains.

        Args:
            dt: Control period [s].
            horizon: Predicted samples of the tracking problem.
            jerk_weight: Jerk penalty relative to the squared position error [s^6].
                The default keeps the closed-loop poles near 0.64 and tracks a 1 Hz,
                0.1 m sine to a micrometre: the legs move as kinematics dictates.
        """
        A, B = triple_integrators(1)
        model = discretize_zoh(A, B, np.array([[1.0, 0.0, 0.0]]), dt)
        pred = condense(model, horizon, horizon)
        H = pred.Theta.T @ pred.Theta + jerk_weight * np.eye(horizon)
        first = np.linalg.solve(H, pred.Theta.T)[0]  # (horizon,)
        self.horizon = horizon
        self._K_r = first  # (horizon,)
        self._K_x = -first @ pred.Psi  # (3,)
        self._A, self._B = model.A_d, model.B_d[:, 0]

    def jerk(self, state: np.ndarray, reference: np.ndarray) -> np.ndarray:
        """Jerk now for masses in ``state`` (..., 3) given ``reference`` (..., horizon) [m]."""
        return state @ self._K_x + reference[..., : self.horizon] @ self._K_r

    def step(self, state: np.ndarray, jerk: np.ndarray) -> np.ndarray:
        """The masses' state one period later, shape (..., 3)."""
        return state @ self._A.T + jerk[..., None] * self._B
