"""How a fall began: which way the robot leaned, which foot carried it, and whether
it stood on an edge, slipped, or the joints were at their torque limit.

Every control period the trial adds what the robot felt (:meth:`FailureMonitor.add`);
after a fall, :meth:`FailureMonitor.diagnose` looks at the ``window_s`` before the
fall's *onset*, the first instant the waist tilted beyond ``onset_tilt_rad`` (the
fall's detection comes later, when its consequences, saturated joints among them,
have set in; without such an instant, the detection itself):

- ``direction``: which way the waist leaned at the onset, in its own heading frame
  ("forward", "backward", "left", "right": the larger of its up axis' forward and
  sideways components);
- ``foot``: the foot that carried most of the load over the window ("left",
  "right"; "both" when neither carried two thirds of it);
- ``edge_contact``: a foot carrying at least ``edge_load`` of the robot's weight (in
  effect, alone: at heel strike and toe-off a foot's CoP sits on its border as a
  matter of course) had
  its centre of pressure (ankle F/T) within ``border_m`` of its sole's border for
  ``edge_cycles`` periods in a row: it stood on an edge or a corner;
- ``slip``: such a loaded foot slid faster than ``slip_mps`` where it presses (the
  true velocity of the sole's point at its centre of pressure, so a foot rolling on
  an edge is not sliding; a diagnosis the controller never sees);
- ``torque_saturation``: a joint's torque was at ``saturation`` of its limit.

Numpy only; per-foot arrays are (left, right).
"""

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FailureSettings:
    """Thresholds of :class:`FailureMonitor`.

    Attributes:
        window_s: How long before the onset to look [s].
        onset_tilt_rad: The waist tilt that marks the onset [rad].
        border_m: Width of the sole's border band [m].
        edge_load: Share of the weight that makes a foot loaded.
        edge_cycles: Periods in a row on the border that make an edge contact.
        slip_mps: Sliding speed of a loaded foot that is a slip [m/s].
        saturation: Fraction of the torque limit that is saturated.
    """

    window_s: float = 0.5
    onset_tilt_rad: float = 0.14
    border_m: float = 0.015
    edge_load: float = 0.6
    edge_cycles: int = 2
    slip_mps: float = 0.05
    saturation: float = 0.98


class FailureMonitor:
    """The last few seconds of a trial, and the diagnosis of a fall (module docstring).

    Args:
        sole_lower: The sole box's lower corner (x, y) in the F/T site frame (2,) [m].
        sole_upper: Its upper corner (2,) [m].
        weight: The robot's weight [N].
        torque_limit: The joints' torque limit [N m].
        dt: The control period [s].
        settings: Thresholds.
    """

    def __init__(self, sole_lower: np.ndarray, sole_upper: np.ndarray, weight: float,
                 torque_limit: float, dt: float,
                 settings: FailureSettings = FailureSettings()):
        self.lower = np.asarray(sole_lower, dtype=float)
        self.upper = np.asarray(sole_upper, dtype=float)
        self.weight, self.limit, self.dt, self.settings = weight, torque_limit, dt, settings
        self._rows: deque = deque(maxlen=int(round(4.0 / dt)) + 1)

    def add(self, t: float, tilt: float, lean: np.ndarray, normal_forces: np.ndarray,
            cops: np.ndarray, sole_speeds: np.ndarray | Callable[[], np.ndarray],
            joint_torques: np.ndarray) -> None:
        """One period: time [s], waist tilt [rad], its lean (2,) (the ground
        projection of the waist's up axis in the waist's heading frame: x forward, y
        left), the feet's normal forces (2,) [N],
        their centres of pressure (2, 2) [m] in the F/T site frames (NaN if not
        loaded), their true sliding speeds (2,) [m/s] (or a function that gives them,
        called only for the periods a diagnosis looks at) and the joint torques (n,)
        [N m]. Kept as given: :meth:`diagnose` judges the periods it looks at."""
        self._rows.append((t, tilt, lean, np.asarray(normal_forces, dtype=float),
                           np.array(cops, dtype=float), sole_speeds, joint_torques))

    def _flags(self, row: tuple) -> tuple[np.ndarray, np.ndarray, bool]:
        """One period's edge contacts (2,), slips (2,) and torque saturation."""
        st = self.settings
        _, _, _, normal, cops, speeds, torques = row
        speeds = speeds() if callable(speeds) else speeds
        loaded = normal >= st.edge_load * self.weight
        with np.errstate(invalid="ignore"):
            border = np.any((cops < self.lower + st.border_m)
                            | (cops > self.upper - st.border_m), axis=1)
        return (loaded & border, loaded & (np.asarray(speeds) > st.slip_mps),
                bool(np.any(np.abs(torques) >= st.saturation * self.limit)))

    def diagnose(self, fall_time: float) -> dict:
        """The fall's diagnosis (see the module docstring): ``onset_s``,
        ``direction``, ``foot``, ``edge_contact``, ``slip``, ``torque_saturation``."""
        st = self.settings
        rows = [r for r in self._rows if r[0] <= fall_time + 1e-9]
        onset = next((r[0] for r in rows if r[1] > st.onset_tilt_rad), fall_time)
        window = [r for r in rows if onset - st.window_s - 1e-9 <= r[0] <= onset + 1e-9]
        if not window:
            return {"onset_s": float(onset), "direction": None, "foot": None,
                    "edge_contact": False, "slip": False, "torque_saturation": False}
        load = np.sum([r[3] for r in window], axis=0)
        share = load / max(load.sum(), 1e-9)
        foot = "left" if share[0] >= 2 / 3 else "right" if share[1] >= 2 / 3 else "both"
        judged = [self._flags(r) for r in window]
        edge = np.array([f[0] for f in judged])
        run = np.zeros(2, dtype=int)
        edge_contact = False
        for flags in edge:
            run = np.where(flags, run + 1, 0)
            edge_contact = edge_contact or bool(np.any(run >= st.edge_cycles))
        return {"onset_s": float(onset), "direction": lean_direction(window[-1][2]),
                "foot": foot, "edge_contact": edge_contact,
                "slip": bool(np.any([f[1] for f in judged])),
                "torque_saturation": bool(any(f[2] for f in judged))}


def lean_direction(lean: np.ndarray) -> str:
    """"forward", "backward", "left" or "right": the larger component of a lean
    (2,) (x forward, y left)."""
    x, y = (float(v) for v in lean)
    if abs(x) >= abs(y):
        return "forward" if x >= 0 else "backward"
    return "left" if y >= 0 else "right"
