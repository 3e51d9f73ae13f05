"""The capture step: a swing foot lands outward when the DCM will be beyond its sole's centre.

On the tiles a robot on one foot falls outward over it, and the fall is decided
where that foot landed: 0.1 s after a touchdown the DCM is normally 4 cm inside
the landed sole's centre, but at the landings that began an outward fall it was
5.7-7.1 cm outside it, beyond the sole's outer edge (README, "Table 2 on
COMAN", the sideways falls; ``benchmarks/fall_trace.py --landings``). Only the foot's placement
can catch such a fall. Here, during each single support, the divergent component
of motion (DCM) of the whole robot's measured COM is predicted to the touchdown
under the stance foot's ZMP reference ``p`` (``xi_dot = omega (xi - p)``):

    xi = c + c_dot / omega,    xi_td = p + (xi - p) exp(omega t_left),

and when ``xi_td`` is beyond the planned landing sole's centre, outward across
that foot, the swing foot moves outward by as much, so that the DCM lands on the
sole's centre line:

    out = clip(((R(yaw)^T (xi_td - f))_y) * s, 0, half_width),    s = +1 left, -1 right,

with ``f`` the planned landing sole centre and ``yaw`` its heading. Nothing moves
when the DCM will land inside the sole's centre (normal walking), nor inward (the
falls never go inward), nor along the foot; the foot's centre stays on its
footprint (half the sole's width, the box of eq. (11)). The applied shift closes
on the wanted one so as to reach it when the swing's horizontal travel ends (each
period by the period's share of the travel left), then is held; at touchdown the
caller moves the landed footstep by it (:meth:`CaptureStep.landed`), so the plan's
ZMP reference and the next steps start from where the foot is.

The COM is the robot's, from the encoders and the IMU (the legs' and the torso's
COMs, :meth:`walking.robot.mass_map.BodyGeometry.com`), and ``p`` and ``f`` are the
plan's: nothing depends on the model that is controlled, so the same rule serves
every model. (The three-mass framework's MPC also decides its landings, inside
the same box, from its estimate, :mod:`walking.control.landing`; the shift here
adds to the landing it decided.) ``c_dot`` is the COM's change over the last two
control periods of the single support (one, on its second period; none on its
first, when the plan frame has just moved to the new support foot). Numpy only;
arrays are per plane (x, y) [m].
"""

import math

import numpy as np

from walking.planar import rotate


class CaptureStep:
    """The swing foot's outward shift each control period (see the module docstring).

    Args:
        omega: The plan's ``sqrt(g / z_c)`` [1/s].
        half_width: Half the footprint's width [m] (the farthest the foot moves).
        dt: The control period [s].
    """

    def __init__(self, omega: float, half_width: float, dt: float):
        self.omega, self.half_width, self.dt = float(omega), float(half_width), float(dt)
        self._step = -1  # the step whose swing the shift belongs to
        self._coms: list[np.ndarray] = []  # this single support's COMs, the last three
        #: The swing foot's current shift (2,) [m], plan frame.
        self.shift = np.zeros(2)
        #: The foot it applies to (0 left, 1 right), or None.
        self.foot: int | None = None
        #: The last predicted DCM at touchdown beyond the landing sole's centre,
        #: outward [m] (negative: inside; NaN until predicted).
        self.overshoot = math.nan

    def dcm(self) -> np.ndarray | None:
        """The measured DCM now (2,) [m], or None until two COMs are measured."""
        coms = self._coms
        if len(coms) < 2:
            return None
        span = len(coms) - 1
        return coms[-1] + (coms[-1] - coms[0]) / (span * self.dt * self.omega)

    def update(self, step: int, foot: int, com: np.ndarray, stance_zmp: np.ndarray,
               landing: np.ndarray, yaw: float, t_left_s: float, travel_left_s: float
               ) -> np.ndarray:
        """The shift (2,) [m] of swing foot ``foot`` (0 left, 1 right) in the single
        support of ``step``.

        Args:
            step: The step whose single support this is.
            foot: The swinging foot (0 left, 1 right).
            com: The robot's measured horizontal COM now (2,) [m], plan frame.
            stance_zmp: The stance foot's ZMP reference now (2,) [m].
            landing: The planned landing sole centre (2,) [m].
            yaw: The landing foot's planned heading [rad].
            t_left_s: The time to the touchdown [s].
            travel_left_s: The time to the end of the swing's horizontal travel
                [s] (the shift is held from then on).
        """
        if step != self._step:
            self._step, self.foot, self._coms = step, foot, []
            self.shift, self.overshoot = np.zeros(2), math.nan
        self._coms = [*self._coms[-2:], np.array(com, dtype=float)[:2]]
        xi = self.dcm()
        if xi is None or travel_left_s <= 0.0:
            return self.shift
        p = np.asarray(stance_zmp, dtype=float)
        xi_td = p + (xi - p) * math.exp(self.omega * max(t_left_s, 0.0))
        outward = 1.0 if foot == 0 else -1.0  # +y of the left foot, -y of the right
        # across the landing foot, in its own frame
        across = float(rotate(-yaw, xi_td - np.asarray(landing, dtype=float))[1])
        self.overshoot = outward * across
        out = min(max(self.overshoot, 0.0), self.half_width)
        wanted = rotate(yaw, np.array([0.0, outward * out]))
        self.shift = self.shift + min(1.0, self.dt / travel_left_s) * (wanted - self.shift)
        return self.shift

    def landed(self) -> tuple[int, np.ndarray] | None:
        """At the touchdown: the landed foot and its shift, once (None when the foot
        did not move); the next swing starts from zero."""
        foot, shift = self.foot, self.shift
        self.foot, self.shift = None, np.zeros(2)
        if foot is None or not np.abs(shift).max() > 1e-6:  # under a micrometre: none
            return None
        return foot, shift
