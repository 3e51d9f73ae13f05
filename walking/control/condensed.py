"""Condensed prediction matrices of a linear model over the MPC horizon (Sect. 6.1).

The ``N_c`` input moves are spread over the ``N_p`` samples of the horizon, each
held for a block of consecutive samples (move blocking). Holding the last move for
the whole tail instead made the frontal-plane QP infeasible on a prototype (see
``paper-notes.md``), so the blocks are as even as ``N_p / N_c`` allows.
"""

from dataclasses import dataclass

import numpy as np

from walking.exceptions import ModelDefinitionError
from walking.models.linear_model import DiscreteModel


def move_blocks(horizon: int, control_moves: int) -> np.ndarray:
    """Index of the input move applied at each horizon sample, of shape (N_p,)."""
    if not 1 <= control_moves <= horizon:
        raise ModelDefinitionError(
            f"need 1 <= N_c <= N_p, got N_c = {control_moves}, N_p = {horizon}"
        )
    sizes = [len(b) for b in np.array_split(np.arange(horizon), control_moves)]
    return np.repeat(np.arange(control_moves), sizes)


@dataclass(frozen=True)
class Prediction:
    """``Y = Psi x0 + Theta z`` over the horizon, outputs stacked sample-major.

    Attributes:
        Psi: Free response, of shape (N_p * p, n).
        Theta: Forced response, of shape (N_p * p, N_c * m).
        Phi: Predicted states' free response, of shape (N_p * n, n).
        Gamma: Predicted states' forced response, of shape (N_p * n, N_c * m).
        blocks: Move index of each horizon sample, of shape (N_p,).
    """

    Psi: np.ndarray
    Theta: np.ndarray
    Phi: np.ndarray
    Gamma: np.ndarray
    blocks: np.ndarray

    def output_rows(self, output: int, n_outputs: int) -> slice:
        """Rows of ``Psi``/``Theta`` holding one output over the horizon."""
        return slice(output, None, n_outputs)


def condense(model: DiscreteModel, horizon: int, control_moves: int) -> Prediction:
    """Predict ``y(k+1|k) ... y(k+N_p|k)`` as an affine function of the moves.

    Args:
        model: The discrete model, eq. (6).
        horizon: N_p, the number of predicted samples.
        control_moves: N_c, the number of free input moves.
    """
    A, B, C = model.A_d, model.B_d, model.C_d
    n, m = B.shape
    blocks = move_blocks(horizon, control_moves)
    Phi = np.zeros((horizon * n, n))
    Gamma = np.zeros((horizon * n, control_moves * m))
    x_free = np.eye(n)  # (n, n)
    x_forced = np.zeros((n, control_moves * m))  # (n, N_c m)
    for j in range(horizon):
        x_forced = A @ x_forced
        b = blocks[j]
        x_forced[:, b * m : (b + 1) * m] += B
        x_free = A @ x_free
        Phi[j * n : (j + 1) * n] = x_free
        Gamma[j * n : (j + 1) * n] = x_forced
    C_bar = np.kron(np.eye(horizon), C)  # (N_p p, N_p n)
    return Prediction(
        Psi=C_bar @ Phi, Theta=C_bar @ Gamma, Phi=Phi, Gamma=Gamma, blocks=blocks
    )
