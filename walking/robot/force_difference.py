"""Foot force difference control (Kajita et al. 2010, "DFz"): in double support, the
difference of the feet's heights follows the error of the difference of their
normal forces, so that a foot on a higher tile than planned does not carry more
than the plan gives it (and tip the robot), and one on a lower tile comes down
until it carries its share.

With ``dF = F_left - F_right`` (the ankle F/T normal forces) and the plan's
``dF_des = (s_left - s_right) (F_left + F_right)`` (its shares of the load,
``PoseTargets.support_loads``), the height difference ``dz = z_left - z_right``
added to the feet's targets (``+dz/2`` on the left, ``-dz/2`` on the right) moves as

    dz' = K (dF - dF_des) - dz / T

while both feet are loaded (above ``contact_n``): a foot that pushes harder than
planned is raised, the other lowered; otherwise (single support, or a foot in
the air) only the leak acts and ``dz`` returns to zero (``T``, ``leak_s``). ``dz``
is clipped to ``max_m``. The gain follows one rule: the loop's discrete gain
``K k dt`` is one half, with ``k`` [N/m] the stiffness with which the force
difference answers a height difference (:func:`gain_for`), so the force error
halves every control period without overshoot.

The same law and settings serve every model. Per-foot arrays are (left, right);
numpy only.
"""

from dataclasses import dataclass

import numpy as np


def gain_for(stiffness_npm: float, dt: float, loop_gain: float = 0.5) -> float:
    """The gain K [m/(N s)] whose discrete loop gain ``K k dt`` is ``loop_gain``.

    Args:
        stiffness_npm: How much the force difference changes per metre of height
            difference [N/m].
        dt: The control period [s].
        loop_gain: The loop's gain per period (below 1: no overshoot).
    """
    return loop_gain / (stiffness_npm * dt)


@dataclass(frozen=True)
class ForceDifferenceSettings:
    """Settings of :class:`ForceDifference` (shared by every model).

    Attributes:
        gain_mpns: ``K`` [m/(N s)].
        leak_s: ``T`` [s].
        max_m: Clip of ``dz`` [m].
        contact_n: Normal force above which a foot is loaded [N].
    """

    gain_mpns: float = 1e-3
    leak_s: float = 1.0
    max_m: float = 0.03
    contact_n: float = 30.0


class ForceDifference:
    """The feet's height difference of the force difference control."""

    def __init__(self, settings: ForceDifferenceSettings = ForceDifferenceSettings()):
        self.settings = settings
        #: The height difference z_left - z_right [m].
        self.dz = 0.0
        #: The last force difference error dF - dF_des [N].
        self.error = 0.0

    def update(self, shares: np.ndarray, normal_forces: np.ndarray, dt: float
               ) -> np.ndarray:
        """Advance by ``dt`` [s]; returns the feet's height offsets (2,) [m].

        Args:
            shares: The plan's share of the load per foot (2,) (``support_loads``).
            normal_forces: The measured normal forces (2,) [N].
            dt: Control period [s].
        """
        st = self.settings
        f = np.asarray(normal_forces, dtype=float)
        s = np.asarray(shares, dtype=float)
        both = bool(np.all(f > st.contact_n) and np.all(s > 0.0))
        self.error = float((f[0] - f[1]) - (s[0] - s[1]) * f.sum()) if both else 0.0
        rate = st.gain_mpns * self.error
        # implicit in the leak (stable for any dt), explicit in the force error
        self.dz = float(np.clip((self.dz + dt * rate) / (1.0 + dt / st.leak_s),
                                -st.max_m, st.max_m))
        return np.array([0.5 * self.dz, -0.5 * self.dz])
