"""Landing compliance: the landing ankle goes soft, so that the sole settles on the
ground it meets, and then holds the slope it settled on.

A blind robot's swing foot arrives flat, at the plan's height; on tiles it lands
across an edge or on a corner, supported on part of its sole, higher or lower than
planned. A stiff ankle keeps the foot at its planned (level) angle, so the weight
rests on the edge and the robot turns about it. Here, per leg:

- from ``soften_at`` of the swing on, the ankle's roll and pitch impedance drops
  to a fraction ``soft_scale`` of its stiffness (damping by the square root: the
  same damping ratio), so the sole meets the ground compliantly;
- from touchdown (the foot's normal force above ``contact_n``) the ankle's targets
  follow the sole's measured slope (its roll and pitch in the world, from the
  encoders and the IMU): the soft spring does not pull the sole back to level, and
  the ground's reaction and the ankle's feed-forward torque (the planned load on
  that foot at its planned centre of pressure, ``walking.sim.mujoco.feedforward``)
  turn it onto the ground under it. With ``leg``, the whole leg is soft and follows
  its measured joints too, so the foot also settles vertically where the ground
  carries the planned load (off by default: on flat ground it made the lateral
  weight transfer of the double support sway);
- once the foot has been loaded for ``hold_s`` (longer, up to ``max_hold_s``,
  while its centre of pressure stays on its sole's border: it still rests on an
  edge and has not settled), the slope is captured and held as
  the offset of the ankle's targets from the IK's (level-foot) ones, the foot's
  measured height becomes the ground the terrain adaptation
  (``walking.robot.touchdown``) keeps for it, and the stiffness ramps back to
  nominal over ``stiffen_s``. The slope, not the ankle angles, is held, so the
  trunk-attitude stabilizer's share of the ankle targets stays in force. The
  stance leg then balances the robot as on flat ground, on a foot that keeps the
  ground's angle; the offset is held until lift-off and goes back to zero in the
  air (first order, ``release_s``).

The double support carries the landing: the other foot is still stiff and loaded
while the new one settles. On flat ground the foot lands level where planned and
the walk changes little. Where the hold outlasts the double support (a late
touchdown), the next swing may wait for it (``max_lift_wait_s``,
:meth:`LandingCompliance.lift_wait`): the other foot then lifts only once the
stance foot's hold is over, so that it does not lift off a sole still turning
onto the ground under it.

Inputs are the joint encoders, the IMU and the ankle F/T normal forces; nothing
of the terrain. Numpy only. Per-foot arrays are (left, right); ankle angles are
(roll about the foot's x, pitch about its y) [rad], as in
``walking.robot.ankle_compliance``.
"""

import math
from dataclasses import dataclass

import numpy as np

from walking.planning.gait import GaitPlan, side_index
from walking.robot.ik import roll_pitch
from walking.robot.kinematics import RobotKinematics, leg_fk
from walking.state_machine import WalkState


def sole_slopes(kin: RobotKinematics, joint_positions: np.ndarray,
                waist_rotation: np.ndarray) -> np.ndarray:
    """Each sole's roll and pitch (2, 2) [rad] in the world's heading frame, from
    the leg joints and the waist's attitude (e.g. the IMU's)."""
    q = np.asarray(joint_positions, dtype=float)
    Rw = np.asarray(waist_rotation, dtype=float)
    return np.array([roll_pitch(Rw @ leg_fk(leg, q[leg.indices])[1]) for leg in kin.legs])


@dataclass(frozen=True)
class LandingSettings:
    """Settings of :class:`LandingCompliance` (shared by every model).

    Attributes:
        soft_scale: Stiffness while soft, as a fraction of the nominal.
        soften_at: Fraction of the swing from which the landing ankle is soft.
        hold_s: Time the leg stays soft once its foot is loaded [s].
        stiffen_s: Time over which the stiffness ramps back to nominal [s].
        release_s: Time constant of the ankle offset's return to zero in the air [s].
        contact_n: Normal force above which a foot is on the ground [N].
        max_hold_s: While its centre of pressure lies on its sole's border (the
            caller tells: on an edge), the foot stays soft past ``hold_s``, up to
            this long after touchdown [s] (COMAN's gait: its double support).
        max_slope_rad: The steepest slope (roll or pitch) the sole follows and
            holds [rad]; beyond it the sole is rolling over, not settling
            (0.25 rad: a 25 mm step under half of COMAN's 0.2 m sole).
        leg: Whether the whole leg (not the ankle alone) goes soft at touchdown
            and follows the measured joints until the foot has settled.
        max_lift_wait_s: How long after its single support's start a swing may
            wait, one control period at a time, while its stance foot is still in
            its contact hold [s] (0: never).
    """

    soft_scale: float = 0.05
    soften_at: float = 0.6
    hold_s: float = 0.08
    stiffen_s: float = 0.06
    release_s: float = 0.04
    contact_n: float = 30.0
    leg: bool = False
    max_hold_s: float = 0.16
    max_slope_rad: float = 0.25
    max_lift_wait_s: float = 0.0


@dataclass(frozen=True)
class LandingCommand:
    """What :meth:`LandingCompliance.update` asks of each leg (left, right).

    Attributes:
        ankle_scale: Ankle roll and pitch stiffness, fraction of nominal (2,).
        leg_scale: The leg's other joints' stiffness, fraction of nominal (2,).
        follow: Whether the leg's joint targets follow the measured joints (2,).
        offsets: Ankle target offsets to add to the IK's (2, 2) [rad].
        settled: Whether the foot's pose was captured this period (2,): its
            measured height is now its ground.
    """

    ankle_scale: np.ndarray
    leg_scale: np.ndarray
    follow: np.ndarray
    offsets: np.ndarray
    settled: np.ndarray


_FREE, _SOFT, _CONTACT, _RAMP = 0, 1, 2, 3  # each leg's mode (stiff, soft in the air, ...)


class LandingCompliance:
    """The landing schedule of both legs (see the module docstring).

    Args:
        plan: The gait plan (read every period: it may be replanned).
        settings: The schedule's settings.
    """

    def __init__(self, plan: GaitPlan, settings: LandingSettings = LandingSettings()):
        self.plan, self.settings = plan, settings
        self.offsets = np.zeros((2, 2))
        self.mode = np.full(2, _FREE)
        self._swing: list[int | None] = [None, None]  # the step a foot swings in
        self._since = np.zeros(2)  # start of the current contact hold or ramp [s]
        self._lifted = -1  # the last step whose swing was let go (lift_wait)

    def lift_wait(self, t: float, dt: float) -> float | None:
        """Whether the swing of the single support in force at ``t`` waits this
        period: the lift-off delay to ask of the plan (its swing lifting off at the
        period's end, ``t + dt`` [s]), or None to let it go.

        It waits while its stance foot is still in its contact hold (its landing
        not yet settled, by this schedule's own rule), up to ``max_lift_wait_s``
        after the phase's start; once let go, a swing does not wait again.
        """
        if not self.settings.max_lift_wait_s:  # off: nothing to look up each period
            return None
        phase = self.plan.phase_at(t)
        if (phase.state is not WalkState.SINGLE_SUPPORT or phase.step < 0
                or phase.step <= self._lifted):
            return None
        delay = t + dt - phase.t_start
        if (self.mode[side_index(phase.stance.side)] == _CONTACT
                and delay <= self.settings.max_lift_wait_s + 1e-9):
            return delay
        self._lifted = phase.step
        return None

    def update(self, t: float, dt: float, normal_forces: np.ndarray,
               slopes: np.ndarray, on_edge: np.ndarray | None = None) -> LandingCommand:
        """The legs' landing command for the period.

        Args:
            t: The period's start [s].
            dt: The control period [s].
            normal_forces: Each foot's normal force (2,) [N] (ankle F/T, positive
                when the ground pushes).
            slopes: Each sole's measured roll and pitch (2, 2) [rad] in the
                world's heading frame (joint encoders and the IMU): on the ground,
                the slope it rests on.
        """
        st = self.settings
        phase = self.plan.phase_at(t)
        swinging = (side_index(phase.other.side)
                    if phase.state is WalkState.SINGLE_SUPPORT else None)
        loaded = np.asarray(normal_forces, dtype=float) > st.contact_n
        follow = np.clip(np.asarray(slopes, dtype=float), -st.max_slope_rad, st.max_slope_rad)
        on_edge = np.zeros(2, dtype=bool) if on_edge is None else np.asarray(on_edge, bool)
        settled = np.zeros(2, dtype=bool)
        for i in range(2):
            if i == swinging:
                if self._swing[i] != phase.step:  # lift-off
                    self._swing[i] = phase.step
                    self.mode[i] = _FREE
                t0, duration = self.plan.swing_window(phase)
                s = (t - t0) / duration
                if self.mode[i] in (_FREE, _RAMP):
                    self.offsets[i] *= math.exp(-dt / st.release_s)
                    self.mode[i] = _SOFT if s >= st.soften_at else _FREE
                    if self.mode[i] == _SOFT:
                        self.offsets[i] = 0.0
            elif self._swing[i] is not None:  # the plan has landed it
                self._swing[i] = None
                if self.mode[i] == _FREE:  # it never softened (a very short swing)
                    self.mode[i] = _SOFT
            if self.mode[i] == _SOFT and loaded[i]:  # touchdown
                self.mode[i], self._since[i] = _CONTACT, t
            if self.mode[i] == _CONTACT:
                if not loaded[i]:  # bounced off: soft in the air again
                    self.mode[i] = _SOFT
                    self.offsets[i] = follow[i]
                elif t - self._since[i] >= st.hold_s and (
                        not on_edge[i] or t - self._since[i] >= st.max_hold_s):  # settled
                    self.mode[i], self._since[i] = _RAMP, t
                    settled[i] = True
                self.offsets[i] = follow[i]
            if self.mode[i] == _RAMP and i != swinging and st.stiffen_s > 0 and (
                    t + dt - self._since[i] >= st.stiffen_s):
                self.mode[i] = _FREE
        ramp = np.clip((t + dt - self._since) / max(st.stiffen_s, 1e-9), 0.0, 1.0)
        soft = st.soft_scale
        ankle = np.where(self.mode == _FREE, 1.0, np.where(
            self.mode == _RAMP, soft + (1.0 - soft) * ramp, soft))
        leg = np.where(self.mode == _CONTACT, soft, np.where(
            self.mode == _RAMP, soft + (1.0 - soft) * ramp, 1.0))
        follow = self.mode == _CONTACT
        if not st.leg:
            leg, follow = np.ones(2), np.zeros(2, dtype=bool)
        return LandingCommand(ankle_scale=ankle, leg_scale=leg, follow=follow,
                              offsets=self.offsets.copy(), settled=settled)
