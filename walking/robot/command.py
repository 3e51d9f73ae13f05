"""The humanoid's command strategy: the model's solution becomes waist and feet targets.

Each control period the MPC applies one jerk to the model's torso mass (the LIPM:
its COM). The waist target follows that mass's motion over the period, the cubic
of the applied jerk from the estimated position, velocity and acceleration, sampled
at ``substeps`` instants, minus the model's torso offset (:class:`MassMap`). The
target is **continuous**: each period adds the mass's displacement to where the
previous period's target ended, instead of restarting from the estimate (whose
correction by the measurements would otherwise make the target jump, and feed
back every gap between commanded and measured motion).

The feet follow the plan: its footsteps are sole centres, so each ankle target is
the planned sole minus the sole offset turned by the foot's heading, which goes
from lift-off to landing heading along the same smoothstep as the horizontal swing.
Where the model decides the landing (the paper's three-mass realization) the swing
foot adds the correction the MPC chose (``CycleSolution.correction``). The waist
heads along the mean of the feet, at the walking height, upright.

Everything is in the plan frame; the IK needs only the feet relative to the waist.
"""

from dataclasses import dataclass

import numpy as np

from walking.models.linear_model import LinearModel, left_torso_right_jerks
from walking.planar import rotate
from walking.planning.gait import GaitPlan
from walking.robot.mass_map import MassMap
from walking.state_machine import WalkState

#: The state as the samples' int arrays hold it (the same booleans, ~4 -> ~1 us).
_SINGLE_SUPPORT = int(WalkState.SINGLE_SUPPORT)


@dataclass(frozen=True)
class PoseTargets:
    """Waist and feet targets at the instants of one control period (plan frame).

    Attributes:
        times: When each target applies (the end of its substep), (k,) [s].
        waist: Waist origin, (k, 3) [m].
        waist_yaw: Waist heading, (k,) [rad].
        ankles: Ankle centres (left, right), (k, 2, 3) [m].
        foot_yaws: Foot headings, (k, 2) [rad].
        soles: Planned sole centres (left, right), (k, 2, 3) [m].
        zmp: The plan's ZMP reference, (k, 2) [m].
        single_support: Whether one foot alone supports, (k,).
        stance: Support foot (0 left, 1 right), (k,).
    """

    times: np.ndarray
    waist: np.ndarray
    waist_yaw: np.ndarray
    ankles: np.ndarray
    foot_yaws: np.ndarray
    soles: np.ndarray
    zmp: np.ndarray
    single_support: np.ndarray
    stance: np.ndarray

    def moved(self, ankles: np.ndarray, waist: np.ndarray | None = None) -> "PoseTargets":
        """These targets with other ankles (k, 2, 3) (and waist (k, 3)) [m]:
        ``dataclasses.replace``'s, without its overhead (~5 -> ~2 us)."""
        return PoseTargets(self.times, self.waist if waist is None else waist,
                           self.waist_yaw, ankles, self.foot_yaws, self.soles, self.zmp,
                           self.single_support, self.stance)

    def support_loads(self, j: int, zmp: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
        """How the plan shares the weight between the feet at instant ``j``.

        Args:
            j: The instant.
            zmp: The ZMP to share it by (2,) [m] (default: the plan's reference at
                ``j``; e.g. the MPC's, which carries its feedback).

        Returns:
            Each foot's share of the weight (2,) and its centre of pressure (2, 3)
            [m]: in single support the stance foot takes it all at the ZMP
            reference; otherwise the ZMP reference, projected on the segment
            between the sole centres, splits it, each foot pressing at its centre.
        """
        soles = self.soles[j].copy()
        soles[:, 2] = 0.0
        share = np.zeros(2)
        zmp = self.zmp[j] if zmp is None else np.asarray(zmp, dtype=float)
        if self.single_support[j]:
            share[self.stance[j]] = 1.0
            soles[self.stance[j], :2] = zmp
            return share, soles
        d = soles[1, :2] - soles[0, :2]
        lam = float(np.clip((zmp - soles[0, :2]) @ d / max(d @ d, 1e-12), 0.0, 1.0))
        share[:] = 1.0 - lam, lam
        return share, soles


class WaistFeetCommand:
    """Command strategy of the humanoid backend (see the module docstring)."""

    #: It reads the first input, the estimate and the swing's correction only.
    uses_horizon = False

    def __init__(self, model: LinearModel, plan: GaitPlan, mass_map: MassMap, dt: float,
                 substeps: int = 5):
        """
        Args:
            model: The controller's model (its torso mass becomes the waist).
            plan: The gait plan (sole centres).
            mass_map: Where the model's masses are on the robot.
            dt: Control period [s].
            substeps: Targets per control period (the IK rate is substeps / dt).
        """
        self.model, self.plan, self.map = model, plan, mass_map
        self._tau = dt * np.arange(1, substeps + 1) / substeps
        tau = self._tau[:, None]
        self._powers = (tau, tau**2, tau**3)
        self._torso: np.ndarray | None = None

    def command(self, cycle) -> tuple[PoseTargets, np.ndarray]:
        """Waist and feet targets over the period, and the model's jerks (2, 3)."""
        ti = self.model.torso_index
        state = cycle.estimate[:, 3 * ti:3 * ti + 3]  # (plane, [p, v, a])
        jerk = cycle.first_input[:, ti]
        if self._torso is None:  # the first period starts from the estimate
            self._torso = state[:, 0].copy()
        tau, tau2, tau3 = self._powers
        torso = self._torso + (state[:, 1] * tau + state[:, 2] * tau2 / 2
                               + jerk * tau3 / 6)  # (k, 2)
        self._torso = torso[-1].copy()
        times = cycle.time + self._tau
        sample = self.plan.sample_feet(times)
        feet = sample.feet.copy()
        feet[:, :, :2] += cycle.correction.at(self._tau)  # where the MPC lands the swing
        yaws = sample.foot_yaws
        cos_sin = np.cos(yaws), np.sin(yaws)
        waist_yaw = np.arctan2(cos_sin[1].sum(-1), cos_sin[0].sum(-1))  # mean_yaw(yaws)
        g = self.map.geometry
        waist = np.empty((times.size, 3))
        waist[:, :2] = torso - rotate(waist_yaw, self.map.torso_offset)
        waist[:, 2] = g.waist_height
        targets = PoseTargets(times, waist, waist_yaw,
                              g.ankles_of_soles(feet, yaws, cos_sin), yaws,
                              feet, sample.zmp, sample.state == _SINGLE_SUPPORT,
                              sample.stance_side)
        return targets, left_torso_right_jerks(self.model, cycle.first_input, cycle.stance)

