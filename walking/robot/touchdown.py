"""Blind walking over uneven ground: the feet's targets follow the ground they meet.

The plan's ground is flat (every sole at z = 0), and the robot knows nothing of
the terrain. On a tile a few centimetres higher than planned, a stiff
position-controlled leg would keep driving its foot down to the plan's ground
after touchdown, so it lifts the waist and tips the robot. This module adapts
the waist and ankle heights of :class:`~walking.robot.command.PoseTargets`
from proprioception only: each foot's normal force from its ankle
force/torque sensor, and each ankle's height from the joint encoders and the
IMU (the measurement's plan frame; only the feet's difference is used).

- **Early touchdown.** Past ``late_swing`` of a swing, once the swing foot's
  normal force exceeds ``contact_force_n``, its ground is where the encoders put
  it at that instant (relative to the support foot); its height target stops
  following the plan's descent and goes there (first order,
  ``foot_time_constant_s``); the horizontal swing goes on. Holding the *target*
  instead pushes the foot into the tile by the leg's tracking lag (1-2 cm).
- **Late touchdown.** A foot that has not felt the ground
  ``search_delay_s`` after the plan landed it (a foot on flat ground loads
  sooner) goes on down at ``search_speed_mps``, at most ``search_depth_m`` below
  where it was expected, until it feels the ground.
- **Ground heights.** Each foot keeps the height of the ground it stands on
  (``heights``) in a vertical reference of the adapter's own (zero: the ground
  it starts on; only differences between the feet and the waist matter to the
  IK). A swing lifts off from that height and aims to land at the support
  foot's height (flat ground ahead), with the plan's apex clearance above the
  higher of the two; the waist's height target follows the mean of the feet's
  heights through a first-order filter (``waist_time_constant_s``).

Every change is continuous: the targets never step. On flat ground no swing
foot loads before its planned landing and every landing foot loads within
``search_delay_s``, so the heights stay zero and the targets are the plan's,
exactly. The same mechanism and settings serve every controller model: it acts
on the robot's targets, after the model's command. Per-side arrays are ordered
(left, right); heights are [m], times [s], forces [N].
"""

import math
from dataclasses import dataclass

import numpy as np

from walking.planning.gait import GaitPlan, side_index
from walking.planning.swing import swing_height
from walking.robot.command import PoseTargets
from walking.state_machine import WalkState


def swing_offset(s: float, lift: float, goal: float, rise: float = 0.5,
                 fall: float = 0.5) -> float:
    """Height [m] to add to the plan's swing foot (planned on flat ground).

    The plan's swing rises from 0 to its apex and comes back to 0
    (:func:`walking.planning.swing.swing_height`). Adding this offset makes it a
    swing from ground ``lift`` to ground ``goal`` with the same apex clearance
    above the higher of the two: the offset is that spline with no clearance.

    Args:
        s: Normalised swing phase (clipped to [0, 1]).
        lift: Ground height at lift-off [m].
        goal: Ground height expected at landing [m].
        rise, fall: The plan's swing profile (``GaitPlan.foot``).
    """
    return float(swing_height(s, lift, goal, 0.0, rise, fall))


@dataclass(frozen=True)
class TerrainSettings:
    """Settings of :class:`TerrainAdaptation` (shared by every model).

    Attributes:
        contact_force_n: Normal force [N] above which a foot is on the ground
            (COMAN weighs about 310 N).
        late_swing: Fraction of the swing after which contact ends it early.
        search_delay_s: Time after the planned landing before a foot that
            feels nothing goes on down [s].
        search_speed_mps: How fast it goes down then [m/s].
        search_depth_m: How far below the expected ground it may go [m].
        foot_time_constant_s: Time constant with which a foot's target goes to
            the height measured at contact [s].
        waist_time_constant_s: Time constant of the waist height's filter [s].
    """

    contact_force_n: float = 30.0
    late_swing: float = 0.5
    search_delay_s: float = 0.04
    search_speed_mps: float = 0.1
    search_depth_m: float = 0.03
    foot_time_constant_s: float = 0.02
    waist_time_constant_s: float = 0.1


def _follow(value: float, goal: float, dt: float, tau: float) -> float:
    """One step of a first-order filter (exact for a constant ``goal``)."""
    return goal if tau <= 0 else value + (1.0 - math.exp(-dt / tau)) * (goal - value)


class TerrainAdaptation:
    """Adapts the waist and ankle heights of each period's targets to the ground
    the feet meet (see the module docstring).

    Heights are sole heights [m] in the adapter's own vertical reference, whose
    zero is the ground the robot starts on; the plan's ground is that zero.
    """

    def __init__(self, plan: GaitPlan, settings: TerrainSettings = TerrainSettings()):
        """
        Args:
            plan: The gait plan (read at every call: it may be replanned).
            settings: Thresholds, speeds and time constants.
        """
        self.plan, self.settings = plan, settings
        #: Ground height under each foot (its last stance), (2,) [m].
        self.heights = np.zeros(2)
        #: The waist's height offset (filtered mean of ``heights``) [m].
        self.waist_offset = 0.0
        #: Each sole's height target last issued, (2,) [m].
        self.soles = np.zeros(2)
        #: What that target adds to the plan's, (2,) [m].
        self.offsets = np.zeros(2)
        self._swing = [None, None]  # per foot: the step it swings in, or None
        self._lift = np.zeros(2)  # ground height at lift-off [m]
        self._goal = np.zeros(2)  # ground height expected at landing [m]
        self._touched = np.ones(2, dtype=bool)  # contact sensed since lift-off
        self._landed_at = np.full(2, -np.inf)  # planned landing time [s]
        self._last_time: float | None = None

    def adapt(self, targets: PoseTargets, normal_forces: np.ndarray,
              ankle_heights: np.ndarray) -> PoseTargets:
        """The period's targets with the ground heights applied.

        Args:
            targets: One period's targets (plan frame), ``k`` substeps.
            normal_forces: Each foot's normal force [N], (2,), at the period's
                start (ankle F/T, positive when the ground pushes the foot).
            ankle_heights: Each ankle's measured height [m], (2,), at the
                period's start, in a frame whose z is level (the plan frame
                of the measurements: encoders and IMU); only their difference
                is used.

        Returns:
            The same targets with ankle z (k, 2) and waist z (k,) offset.
        """
        st = self.settings
        loaded = np.asarray(normal_forces, dtype=float) > st.contact_force_n
        z = np.asarray(ankle_heights, dtype=float)
        support = side_index(self.plan.phase_at(float(targets.times[0]) - 1e-6).stance.side)
        measured = self.heights[support] + z - z[support]  # sole heights now
        ankles, waist = targets.ankles.copy(), targets.waist.copy()
        last = self._last_time if self._last_time is not None else float(targets.times[0])
        for j, t in enumerate(targets.times):
            t = float(t)
            dt, last = max(t - last, 0.0), t
            phase = self.plan.phase_at(t)
            swinging = (side_index(phase.other.side)
                        if phase.state is WalkState.SINGLE_SUPPORT else None)
            for i in range(2):
                plan_z = float(targets.soles[j, i, 2])
                if i == swinging:
                    self.soles[i] = self._swing_step(i, phase, t, dt, plan_z, loaded[i],
                                                     measured[i])
                    self.offsets[i] = self.soles[i] - plan_z
                else:
                    if self._swing[i] is not None:  # the plan has just landed it
                        self._land(i, phase.t_start)
                    self.offsets[i] = self._stance_step(i, t, dt, plan_z, loaded[i],
                                                        measured[i])
                    self.soles[i] = plan_z + self.offsets[i]
                ankles[j, i, 2] += self.offsets[i]
            self.waist_offset = _follow(self.waist_offset, float(self.heights.mean()), dt,
                                        st.waist_time_constant_s)
            waist[j, 2] += self.waist_offset
        self._last_time = last
        return targets.moved(ankles, waist)

    def settle(self, i: int, time: float, ankle_heights: np.ndarray) -> None:
        """Foot ``i`` has settled on the ground: its ground is where the encoders
        put it now (relative to the support foot at ``time``, as in :meth:`adapt`),
        and its target goes there (e.g. after a compliant landing,
        ``walking.robot.landing_compliance``)."""
        z = np.asarray(ankle_heights, dtype=float)
        support = side_index(self.plan.phase_at(time - 1e-6).stance.side)
        if i == support:
            return
        self._touch(i, float(self.heights[support] + z[i] - z[support]))
        self.soles[i] = self.heights[i]

    def _touch(self, i: int, measured: float) -> None:
        """Contact sensed: the foot's ground is where the encoders put it."""
        self._touched[i] = True
        self.heights[i] = measured

    def _swing_step(self, i: int, phase, t: float, dt: float, plan_z: float, loaded: bool,
                    measured: float) -> float:
        """Sole height target of swing foot ``i`` at ``t``."""
        if self._swing[i] != phase.step:  # lift-off: from where the foot stands
            self._swing[i] = phase.step
            self._lift[i] = self.heights[i]
            self._goal[i] = self.heights[1 - i]  # the ground ahead as under the support
            self._touched[i] = False
        t0, duration = self.plan.swing_window(phase)  # a late lift-off starts it later
        s = (t - t0) / duration
        if not self._touched[i] and loaded and s >= self.settings.late_swing:
            self._touch(i, measured)  # early touchdown
        if self._touched[i]:
            return _follow(self.soles[i], self.heights[i], dt,
                           self.settings.foot_time_constant_s)
        foot = self.plan.foot
        return plan_z + swing_offset(s, self._lift[i], self._goal[i], foot.swing_rise,
                                     foot.swing_fall)

    def _land(self, i: int, t_landed: float) -> None:
        """The plan's landing of foot ``i``: without contact, its ground is taken
        where it was expected (and the search starts from there)."""
        self._swing[i] = None
        self._landed_at[i] = t_landed
        if not self._touched[i]:
            self.heights[i] = self._goal[i]

    def _stance_step(self, i: int, t: float, dt: float, plan_z: float, loaded: bool,
                     measured: float) -> float:
        """Offset of foot ``i``'s target on the ground (or looking for it) from the
        plan's (filtered: the plan's own landing stays as it is)."""
        st = self.settings
        if not self._touched[i]:
            searching = t - self._landed_at[i] > st.search_delay_s
            if loaded:
                self._touched[i] = True
                if searching:  # found below the expected ground
                    self._touch(i, measured)
            elif searching:
                self.heights[i] = max(self.heights[i] - st.search_speed_mps * dt,
                                      self._goal[i] - st.search_depth_m)
        return _follow(self.offsets[i], self.heights[i] - plan_z, dt, st.foot_time_constant_s)
