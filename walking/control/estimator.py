"""State estimation from noisy measurements: a steady-state Kalman filter (Sect. 7.1.2).

The filter runs on the same discrete model as the MPC, one plane at a time. Its gain
comes from the discrete algebraic Riccati equation, so it is fixed for a walk and a
cycle costs two small matrix-vector products. Trusting the model this way is what
keeps the loop stable: a prototype that reset the MPC state to the raw measurement
each cycle fell within seconds (``humanoid-notes.md``).
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from walking.exceptions import StateError
from walking.models.linear_model import DiscreteModel


@dataclass(frozen=True)
class EstimatorSettings:
    """Noise model behind the Kalman gain.

    Attributes:
        measurement_std: Standard deviation of each measured output [m].
        jerk_std: Standard deviation of the unmodelled jerk per mass [m/s^3]
            (process noise entering through the input matrix).
        measure_zmp: Whether the measured ZMP corrects the estimate besides the
            mass positions. The three-mass model explains the plant's ZMP; the
            LIPM does not (the legs' inertia is missing from it), so for it the
            ZMP residual is model error rather than noise.
    """

    measurement_std: float = 0.02
    jerk_std: float = 0.001
    measure_zmp: bool = True


class KalmanEstimator:
    """``x+ = A x + B u``; ``x = x+ + K (y - C x+)``, for both planes at once."""

    def __init__(
        self,
        model: DiscreteModel,
        measurement_matrix: np.ndarray,
        settings: EstimatorSettings,
        x0: np.ndarray,
    ):
        """Compute the steady-state gain and start from a known state.

        Args:
            model: The controller's discrete model.
            measurement_matrix: ``C`` mapping the state to the measured outputs,
                of shape (p, n).
            settings: Noise model.
            x0: Initial state of both planes, of shape (2, n).
        """
        A, B, C = model.A_d, model.B_d, np.asarray(measurement_matrix, dtype=float)
        n, p = A.shape[0], C.shape[0]
        Q = settings.jerk_std**2 * (B @ B.T) + 1e-12 * np.eye(n)
        R = settings.measurement_std**2 * np.eye(p)
        P = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R)  # prior covariance
        self.gain = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)  # (n, p)
        self._A, self._B, self._C = A, B, C
        self.state = np.array(x0, dtype=float).reshape(2, n)

    def predict(self, u: np.ndarray) -> np.ndarray:
        """Propagate both planes with the applied inputs (2, m); returns (2, n)."""
        self.state = self.state @ self._A.T + np.asarray(u) @ self._B.T
        return self.state

    def correct(self, y: np.ndarray) -> np.ndarray:
        """Correct both planes with measured outputs (2, p); returns (2, n)."""
        y = np.asarray(y, dtype=float)
        if y.shape != (2, self._C.shape[0]) or not np.all(np.isfinite(y)):
            raise StateError(f"measurements must be finite of shape (2, {self._C.shape[0]}), "
                             f"got {y.shape}")
        self.state = self.state + (y - self.state @ self._C.T) @ self.gain.T
        return self.state

    def permute(self, P: np.ndarray) -> None:
        """Relabel the state (e.g. swap the legs' roles at touchdown)."""
        self.state = self.state @ P.T
