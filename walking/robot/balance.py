"""Whole-body balance feedback: the wanted ZMP follows the measured divergent component
of motion (DCM).

The feed-forward torques and the foot stabilizers (:mod:`walking.robot.foot_stabilizers`)
put each foot's centre of pressure where a wanted ZMP says. Without feedback that is
the plan's ZMP reference, whatever the body does, and the MPC sees what the body does
only through the estimator, which trusts its model (:mod:`walking.control.estimator`):
walking blind on tiles, a body that lags its commanded motion (a foot resting on an
edge, a step landing short) was 7 cm behind the estimate before it fell. Here the
wanted ZMP moves with the error of the DCM (Englsberger et al. 2015; the DCM feedback
of Caron et al. 2019, ``stabilizer-notes.md``):

    zmp_wanted = zmp + gain (xi - xi_c),    xi = c + c_dot / omega,

with ``c`` the waist's horizontal position in the plan frame (measured: the encoders
and the IMU; commanded: the framework's target for that instant), ``c_dot`` its change
over one control period, and ``omega = sqrt(g / z_c)`` the plan's. The waist stands
for the COM: in the walking pose their offset is fixed in the body. For the LIPM
``xi_dot = omega (xi - zmp)``, so the error obeys ``e_dot = omega (1 - gain) e``:
``gain = 1`` is the smallest gain that stops it diverging, a larger one makes it
converge at ``omega (gain - 1)``, and 0 switches the feedback off.

The same law, gain and rates serve every model: it acts on the robot's set points,
after the model's command. Arrays are per plane (x, y) [m]. Numpy only.
"""

import numpy as np


class DcmFeedback:
    """The wanted ZMP's shift each control period (see the module docstring).

    Args:
        omega: The plan's ``sqrt(g / z_c)`` [1/s].
        gain: The feedback gain (dimensionless; 1: the error stops growing).
        dt: The control period [s].
    """

    def __init__(self, omega: float, gain: float, dt: float):
        self.omega, self.gain, self.dt = float(omega), float(gain), float(dt)
        self._commanded: np.ndarray | None = None  # the waist commanded for now
        self._error: np.ndarray | None = None  # the last period's waist error
        #: The last shift returned, (2,) [m].
        self.shift = np.zeros(2)

    def update(self, measured: np.ndarray, commanded_next: np.ndarray) -> np.ndarray:
        """The wanted ZMP's shift now, (2,) [m] (zero until two periods are measured).

        Args:
            measured: The waist's horizontal position now, (2,) [m], plan frame.
            commanded_next: The one commanded for the period's end, (2,) [m], which
                the next call is measured against.
        """
        shift = np.zeros(2)
        if self._commanded is not None:
            error = np.asarray(measured, dtype=float)[:2] - self._commanded
            if self._error is not None:
                rate = (error - self._error) / self.dt
                shift = self.gain * (error + rate / self.omega)
            self._error = error
        self._commanded = np.array(commanded_next, dtype=float)[:2]
        self.shift = shift
        return shift
