"""The foot stabilizers of every model, each from the ankle F/T sensors, in one place.

Once per control period, around the leg IK:

- before it, the **force difference control** (:mod:`walking.robot.force_difference`)
  offsets the feet's height targets in double support;
- after it, the **landing compliance** (:mod:`walking.robot.landing_compliance`)
  softens the landing leg, lets it settle, holds the slope its sole settled on and
  tells the terrain adaptation (:mod:`walking.robot.touchdown`) the foot's new
  ground; and the **foot damping control** (:mod:`walking.robot.ankle_compliance`)
  turns each loaded ankle's targets towards the centre of pressure (CoP) the plan
  wants.

Each is switched on by its settings (None: off), so an ablation is a sweep over
them. The targets' shares and CoPs are the plan's (``PoseTargets.support_loads``),
shared by the ZMP the caller gives (the MPC's). :attr:`FootStabilizers.telemetry`
holds what each did this period. Numpy only; per-foot arrays are (left, right).
"""

from dataclasses import dataclass

import numpy as np

from walking.planning.gait import GaitPlan
from walking.robot.ankle_compliance import AnkleCompliance, ComplianceGains, planned_points
from walking.robot.command import PoseTargets
from walking.robot.force_difference import ForceDifference, ForceDifferenceSettings
from walking.robot.kinematics import RobotKinematics
from walking.robot.landing_compliance import LandingCompliance, LandingSettings, sole_slopes
from walking.robot.sensors import foot_cop
from walking.robot.touchdown import TerrainAdaptation

#: A loaded foot whose centre of pressure lies this close to its sole's border rests
#: on an edge or a corner [m] (the plan keeps its own CoPs inside 0.9 of the sole,
#: 10 mm from COMAN's border at the ends).
EDGE_BAND_M = 0.015


@dataclass(frozen=True)
class FootStabilizerSettings:
    """Which foot stabilizers run, with their settings (None: off).

    Attributes:
        landing: The landing compliance.
        force_difference: The force difference control in double support.
        ankle: The foot damping (ankle CoP) control.
    """

    landing: LandingSettings | None = None
    force_difference: ForceDifferenceSettings | None = None
    ankle: ComplianceGains | None = None


class FootStabilizers:
    """The foot stabilizers of one trial (see the module docstring).

    Args:
        kinematics: The robot's legs and F/T mounting.
        plan: The gait plan.
        sole_offsets: Each sole centre from its ankle in the foot frame (2, 2) [m].
        settings: Which stabilizers run.
        adaptation: The terrain adaptation, told where a settled foot's ground is.
    """

    def __init__(self, kinematics: RobotKinematics, plan: GaitPlan, sole_offsets: np.ndarray,
                 settings: FootStabilizerSettings,
                 adaptation: TerrainAdaptation | None = None):
        self.kinematics, self.settings, self.adaptation = kinematics, settings, adaptation
        self.sole_offsets = np.asarray(sole_offsets, dtype=float)
        self.landing = (LandingCompliance(plan, settings.landing)
                        if settings.landing is not None else None)
        self.force_difference = (ForceDifference(settings.force_difference)
                                 if settings.force_difference is not None else None)
        self.ankle = (AnkleCompliance(settings.ankle, kinematics.ft_height)
                      if settings.ankle is not None else None)
        self._ankles, self._signs = kinematics.ankle_joints()
        # the sole's box less its edge band (F/T frame): a CoP outside is on an edge
        leg0 = kinematics.legs[0]
        self._inner = (leg0.sole_centre[:2] - leg0.sole_half[:2] + EDGE_BAND_M,
                       leg0.sole_centre[:2] + leg0.sole_half[:2] - EDGE_BAND_M)
        self.stiffness = np.ones(kinematics.n_joints)
        #: Each loaded foot's measured centre of pressure in its F/T site frame (2, 2)
        #: [m] in the last period (NaN in the air).
        self.cops = np.full((2, 2), np.nan)
        #: What the stabilizers did in the last period (arrays, for the log).
        self.telemetry: dict[str, np.ndarray | float] = {}

    def adjust_targets(self, targets: PoseTargets, shares: np.ndarray,
                       normal_forces: np.ndarray, dt: float) -> PoseTargets:
        """The period's targets with the force difference control's feet heights.

        Args:
            targets: The period's targets (plan frame).
            shares: The plan's shares of the load (2,).
            normal_forces: The feet's measured normal forces (2,) [N].
            dt: Control period [s].
        """
        if self.force_difference is None:
            return targets
        lift = self.force_difference.update(shares, normal_forces, dt)
        self.telemetry["dfz_height_m"] = float(self.force_difference.dz)
        self.telemetry["dfz_force_error_n"] = float(self.force_difference.error)
        ankles = targets.ankles.copy()
        ankles[:, :, 2] += lift
        return targets.moved(ankles)

    def adjust_joints(self, t: float, dt: float, q: np.ndarray, targets: PoseTargets,
                      cops: np.ndarray, joint_positions: np.ndarray,
                      waist_rotation: np.ndarray, forces: np.ndarray, torques: np.ndarray,
                      ankle_heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The period's joint targets (k, n) with the landing and ankle offsets, and
        each joint's stiffness scale (n,).

        Args:
            t: The period's start [s].
            dt: Control period [s].
            q: The IK's joint targets (k, n) [rad].
            targets: The period's targets (plan frame).
            cops: The plan's centre of pressure per foot (2, 2+) [m], plan frame.
            joint_positions: The measured joints (n,) [rad].
            waist_rotation: The waist's measured attitude (3, 3) (the IMU's).
            forces, torques: Raw ankle F/T readings (2, 3).
            ankle_heights: The ankles' measured heights (2,) [m] (plan frame).
        """
        q = np.array(q, dtype=float)
        j = len(targets.times) // 2
        wanted = planned_points(cops, targets.soles[j], targets.foot_yaws[j],
                                self.sole_offsets)
        normal = -np.asarray(forces, dtype=float)[:, 2]
        loaded = normal > self.kinematics.contact_threshold
        self.cops = np.full((2, 2), np.nan)
        for i in np.flatnonzero(loaded):
            self.cops[i] = foot_cop(forces[i], torques[i], self.kinematics.ft_height)[:2]
        cop_error = self.cops - wanted
        self.telemetry["cop_error_m"] = cop_error
        if self.landing is not None:
            lo, hi = self._inner
            cop = cop_error + wanted
            with np.errstate(invalid="ignore"):
                edge = np.any((cop < lo) | (cop > hi), axis=1)
            land = self.landing.update(t, dt, normal, sole_slopes(
                self.kinematics, joint_positions, waist_rotation), edge)
            q[:, self._ankles] += self._signs * land.offsets.ravel()
            for i, leg in enumerate(self.kinematics.legs):
                self.stiffness[leg.indices] = land.leg_scale[i]
                if land.follow[i]:
                    q[:, leg.indices] = np.asarray(joint_positions)[leg.indices]
                if land.settled[i] and self.adaptation is not None:
                    self.adaptation.settle(i, t, ankle_heights)
            self.stiffness[self._ankles] = np.repeat(land.ankle_scale, 2)
            self.telemetry["landing_mode"] = self.landing.mode.copy()
            self.telemetry["landing_offsets_rad"] = land.offsets
        if self.ankle is not None:
            offsets = self.ankle.update(forces, torques, wanted, dt)
            q[:, self._ankles] += self._signs * offsets.ravel()
            self.telemetry["ankle_offsets_rad"] = offsets
        return q, self.stiffness.copy()
