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
from walking.robot.compiled import CompiledStage, same_bits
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
        self._powers = np.array([tau, tau**2, tau**3])[:, :, 0]  # (3, k)
        self._torso: np.ndarray | None = None

    def command(self, cycle) -> tuple[PoseTargets, np.ndarray]:
        """Waist and feet targets over the period, and the model's jerks (2, 3)."""
        ti = self.model.torso_index
        state = cycle.estimate[:, 3 * ti:3 * ti + 3]  # (plane, [p, v, a])
        jerk = cycle.first_input[:, ti]
        if self._torso is None:  # the first period starts from the estimate
            self._torso = state[:, 0].copy()
        times = cycle.time + self._tau
        sample = self.plan.sample_feet(times)
        correction = cycle.correction.at(self._tau)  # where the MPC lands the swing
        yaws = sample.foot_yaws
        compiled = COMMAND_STAGE(self.map)
        if compiled is None:
            pose = numpy_pose_targets(self.map, self._torso, state, jerk, self._powers,
                                      sample.feet, correction, yaws)
        else:
            kernel, table = compiled
            pose = kernel(self._torso, np.ascontiguousarray(state), np.ascontiguousarray(jerk),
                          self._powers, np.ascontiguousarray(sample.feet), correction,
                          np.ascontiguousarray(yaws), table)
        self._torso, waist, waist_yaw, ankles, soles = pose
        targets = PoseTargets(times, waist, waist_yaw, ankles, yaws, soles, sample.zmp,
                              sample.state == _SINGLE_SUPPORT, sample.stance_side)
        return targets, left_torso_right_jerks(self.model, cycle.first_input, cycle.stance)


def numpy_pose_targets(mass_map: MassMap, torso0: np.ndarray, state: np.ndarray,
                       jerk: np.ndarray, powers: np.ndarray, feet: np.ndarray,
                       correction: np.ndarray, yaws: np.ndarray) -> tuple[np.ndarray, ...]:
    """One period's targets from the torso mass's motion and the plan, with numpy (the
    reference of :mod:`walking.robot.command_kernel`).

    Args:
        mass_map: Where the model's masses are on the robot.
        torso0: The torso mass's target at the period's start (2,) [m].
        state: Its ``(p, v, a)`` per plane (2, 3); ``jerk`` its jerk (2,).
        powers: ``tau``, ``tau^2``, ``tau^3`` of the substeps (3, k) [s^i].
        feet: The plan's sole centres (k, 2, 3) [m]; ``correction`` the swing
            foot's from the plan (k, 2, 2) [m]; ``yaws`` the feet's headings (k, 2).

    Returns:
        The torso mass's position at the period's end (2,), the waist (k, 3), its
        heading (k,), the ankles and the corrected sole centres (k, 2, 3).
    """
    tau, tau2, tau3 = (p[:, None] for p in powers)
    torso = torso0 + (state[:, 1] * tau + state[:, 2] * tau2 / 2
                      + jerk * tau3 / 6)  # (k, 2)
    soles = feet.copy()
    soles[:, :, :2] += correction
    cos_sin = np.cos(yaws), np.sin(yaws)
    waist_yaw = np.arctan2(cos_sin[1].sum(-1), cos_sin[0].sum(-1))  # mean_yaw(yaws)
    g = mass_map.geometry
    waist = np.empty((tau.size, 3))
    waist[:, :2] = torso - rotate(waist_yaw, mass_map.torso_offset)
    waist[:, 2] = g.waist_height
    return (torso[-1].copy(), waist, waist_yaw, g.ankles_of_soles(soles, yaws, cos_sin),
            soles)


def command_table(mass_map: MassMap) -> np.ndarray:
    """The kernel's figures of the robot (8,): the torso offset (2) [m], the waist's
    and the ankle's heights [m], the sole offsets (left x, y, right x, y) [m]."""
    g = mass_map.geometry
    return np.array([*np.asarray(mass_map.torso_offset, dtype=float)[:2], g.waist_height,
                     g.ankle_height, *np.asarray(g.sole_offsets, dtype=float).ravel()])


def _load_kernel(mass_map: MassMap) -> tuple:
    """The compiled targets and the robot's table (importing it compiles it)."""
    from walking.robot.command_kernel import command_kernel
    return command_kernel, command_table(mass_map)


def _same_as_numpy(mass_map: MassMap, compiled: tuple) -> bool:
    """Whether the kernel gives :func:`numpy_pose_targets`'s arrays to the last bit
    on 300 random periods of the robot (one to five substeps; headings all round,
    the feet's opposite at times; a swing correction or none)."""
    kernel, table = compiled
    rng = np.random.default_rng(43)
    for n in range(300):
        k = 1 + n % 5
        tau = 0.02 * np.arange(1, k + 1) / k
        powers = np.array([tau, tau**2, tau**3])
        yaws = rng.uniform(-np.pi, np.pi, (k, 2))
        if n % 7 == 0:
            yaws[:, 1] = yaws[:, 0] + np.pi  # opposite: the mean's atan2 at 0 / 0
        correction = rng.normal(0.0, 0.01, (k, 2, 2)) * (n % 2)
        args = (rng.normal(0.0, 1.0, 2), rng.normal(0.0, 1.0, (2, 3)) * (1.0, 0.5, 5.0),
                rng.normal(0.0, 100.0, 2), powers, rng.normal(0.0, 1.0, (k, 2, 3)),
                correction, yaws)
        if not same_bits(numpy_pose_targets(mass_map, *args), kernel(*args, table)):
            return False
    return True


#: The targets' choice of path per robot (:mod:`walking.robot.compiled`).
COMMAND_STAGE = CompiledStage("command", _load_kernel, _same_as_numpy)
