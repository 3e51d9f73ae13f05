"""One control cycle of Fig. 2: state machine -> planner -> estimator + MPC -> command.

:class:`WalkingFramework` is shared by every model and both backends. The cycle
(state machine, planner, estimator, MPC) is the same code everywhere; the model
is one of three, and what the MPC's solution becomes is a small
:class:`CommandStrategy` per backend.

The models, and how each drives a robot whose legs are kinematic chains (COMAN,
and the model plant unless its legs are free):

- the LIPM (:class:`~walking.models.LipmModel`): one mass, the robot's COM; its
  jerk moves the waist (the COM less its offset from the waist in the built pose);
- the three-mass model with its legs bound to the feet
  (:class:`~walking.models.BoundThreeMass`): the torso mass is the state, the leg
  masses follow from the feet and the torso and enter eq. (4) as known
  inputs.
  With ``decide_landing`` (the paper's realization, Fig. 2) the MPC also decides
  where the swing foot lands, inside eq. (11)'s box: the swing mass it plans sets
  the swing ankle (:mod:`walking.control.landing`); without it (the legs as
  prescribed inputs) the torso's jerk is the only decision;
- the free three-mass model of eq. (5) (:class:`~walking.models.ThreeMassModel`),
  the paper's MATLAB plant only: its three jerks drive three free masses.

After every touchdown the planner puts the landed footstep where the command
landed the foot, so the ZMP references and bounds follow the feet the MPC placed
(where the feet follow the plan, nothing changes); the later footholds stay where
the planner wants them, so the next step makes up for the landing. A robot whose
feet do not land where commanded (blocked by a higher tile, sliding) can also
tell the framework where the sensors measured the landed sole
(:meth:`WalkingFramework.land_measured`, leg odometry): the footstep moves there,
the later footholds again stay. The estimator propagates what the robot executed:
the jerk of the mass the waist follows (every jerk on a plant with free legs).

The MPC works in the robot's heading frame: each cycle the estimate, references
and bounds are turned by the heading the plan has now (the mean of the feet's), and
the solution is turned back. The models are the same in every direction, so this
changes nothing but the ZMP boxes of eq. (12): axis-aligned in the MPC's planes,
they fit a turned foot badly (a sole at 90 degrees keeps half of each side), and
on a curved walk they would hold a model whose ZMP prediction includes the legs
to a box a fraction of its foot.

The framework never imports a simulator or a recorder: it takes measurements and
returns a command and a :class:`Telemetry` record of everything it computed.
"""

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from walking.control.estimator import EstimatorSettings, KalmanEstimator
from walking.control.follower import ReferenceFollower
from walking.control.landing import LandingDecision, SwingCorrection, min_jerk
from walking.control.mpc import MpcSettings, MpcSolution, PlaneReferences, WalkingMpc
from walking.exceptions import ModelDefinitionError, PlanningError
from walking.models.bound_legs import BoundThreeMass, second_difference
from walking.models.linear_model import LinearModel, by_stance, left_torso_right_jerks
from walking.planar import mean_yaw, rot2
from walking.planning.footsteps import Footstep
from walking.planning.gait import GaitPlan, GaitSample, side_index
from walking.state_machine import WalkingStateMachine, WalkState

#: The landing is decided (and eq. (11)'s box imposed) only while at least this
#: many samples remain to it: a landing in the next samples is already fixed by
#: the foot's motion, and the row would only be ill-conditioned.
LANDING_MIN_SAMPLES = 3
#: The state as the samples' int arrays hold it (the same booleans, ~4 -> ~1 us).
_DOUBLE_SUPPORT = int(WalkState.DOUBLE_SUPPORT)


@dataclass(frozen=True)
class FrameworkSettings:
    """Settings shared by every model.

    Attributes:
        control_dt: Control period T_s [s].
        mpc: MPC horizon, weights and solver.
        estimator: Noise model of the Kalman filter.
    """

    control_dt: float = 0.02
    mpc: MpcSettings = MpcSettings()
    estimator: EstimatorSettings = EstimatorSettings()


@dataclass(frozen=True)
class Telemetry:
    """Everything one control cycle computed (arrays per plane: x then y).

    Attributes:
        time: Cycle time [s].
        state: Walking state.
        step: Step index (-1 before the first step).
        stance_side: Support foot (0 left, 1 right).
        measured: Measurements the estimator used, of shape (2, p) [m] (the ZMP
            less the legs' known part for the bound three-mass model).
        estimate: Estimated state after correction, of shape (2, n).
        references: Model-output references over the horizon, (2, N_p, p) [m].
        zmp_lower: ZMP bounds over the horizon, of shape (2, N_p) [m], in the MPC's
            frame (the plan's turned by ``mpc_frame_yaw``).
        zmp_upper: Likewise.
        predicted_outputs: The MPC's predicted outputs, of shape (2, N_p, p) [m]
            (the ZMP with the legs' known part).
        first_input: The model input applied, of shape (2, m) [m/s^3].
        mass_jerks: Jerks sent to the plant (left, torso, right), of shape (2, 3).
        slack: ZMP-constraint slack per plane, of shape (2,) [m].
        iterations: Solver iterations per plane, of shape (2,).
        solve_time_s: MPC wall time per plane, of shape (2,) [s].
        zmp_reference: ZMP reference now, of shape (2,) [m].
        hip_reference: Hip reference now, of shape (2,) [m].
        estimated_zmp: ZMP of the estimated state, of shape (2,) [m].
        estimated_masses: Estimated mass positions, (1, 2) for the LIPM's COM,
            else (3, 2) ordered (left leg, torso, right leg) [m].
        zmp_offset: The legs' known part of the ZMP now, of shape (2,) [m].
        landing_correction: The swing foot's chosen landing correction ``D``, (2,)
            [m] (zero when no landing is decided).
        mpc_frame_yaw: The heading the MPC's planes were turned to [rad].
    """

    time: float
    state: WalkState
    step: int
    stance_side: int
    measured: np.ndarray
    estimate: np.ndarray
    references: np.ndarray
    zmp_lower: np.ndarray
    zmp_upper: np.ndarray
    predicted_outputs: np.ndarray
    first_input: np.ndarray
    mass_jerks: np.ndarray
    slack: np.ndarray
    iterations: np.ndarray
    solve_time_s: np.ndarray
    zmp_reference: np.ndarray
    hip_reference: np.ndarray
    estimated_zmp: np.ndarray
    estimated_masses: np.ndarray
    zmp_offset: np.ndarray
    landing_correction: np.ndarray
    mpc_frame_yaw: float


def _turn(yaw: float, planes: np.ndarray, rotation: np.ndarray | None = None) -> np.ndarray:
    """Arrays whose first axis is the plane (x, y) turned by ``yaw`` [rad] (by
    ``rotation``, ``rot2(yaw)``, when given): ``np.tensordot(rot2(yaw), planes, 1)``,
    the same product without its overhead."""
    a = np.asarray(planes, dtype=float)
    R = rot2(yaw) if rotation is None else rotation
    return np.dot(R, a.reshape(a.shape[0], -1)).reshape(a.shape)


@dataclass(frozen=True)
class FootCorrection:
    """The swing foot's commanded correction from the plan over one cycle.

    Attributes:
        side: The swinging foot (0 left, 1 right), or None.
        state: Its correction ``(d, d', d'')`` per plane now, (2, 3).
        target: Its landing correction, (2,) [m].
        remaining: Time to its planned landing [s].
    """

    side: int | None
    state: np.ndarray
    target: np.ndarray
    remaining: float

    def at(self, times_ahead: np.ndarray) -> np.ndarray:
        """Each foot's correction (n, 2, 2) [m] at ``times_ahead`` from now [s]."""
        out = np.zeros((np.size(times_ahead), 2, 2))
        if self.side is not None:
            correction = SwingCorrection()
            correction.state, correction.target = self.state, self.target
            out[:, self.side] = correction.trajectory(self.remaining, times_ahead,
                                                      derivatives=False)[..., 0]
        return out


@dataclass(frozen=True)
class CycleSolution:
    """What one cycle's estimator and MPC produced, for the command strategy.

    Attributes:
        time: Cycle time [s].
        stance: Support foot (0 left, 1 right).
        estimate: Estimated state after correction, of shape (2, n).
        first_input: The model input applied now, of shape (2, m) [m/s^3].
        solutions: Each plane's MPC solution.
        horizon: The plan sampled over the horizon (``time + dt ... + N_p dt``).
        feet: The commanded sole centres over the horizon, (N_p, 2, 2) [m]: the
            plan's, with the swing foot's correction (None for a strategy whose
            ``uses_horizon`` is False).
        correction: The swing foot's correction within this cycle.
    """

    time: float
    stance: int
    estimate: np.ndarray
    first_input: np.ndarray
    solutions: list[MpcSolution]
    horizon: GaitSample
    feet: np.ndarray
    correction: FootCorrection


class CommandStrategy(Protocol):
    """How the model's solution becomes a backend's command (one per backend).

    A strategy that reads nothing over the horizon (neither ``CycleSolution.feet``
    nor the solutions' ``predicted_states``) may say so with a class attribute
    ``uses_horizon = False``: the framework then computes neither (they are None).
    """

    def command(self, cycle: CycleSolution) -> tuple[Any, np.ndarray]:
        """The backend's command, and the jerks it amounts to for the masses (left,
        torso, right) per plane, of shape (2, 3) [m/s^3] (zero where none)."""
        ...


class PlantCommand:
    """The model plant's command: one jerk per plant mass (left, torso, right).

    The model's torso jerk (the LIPM's COM jerk: on the plant its COM sits on the
    torso in the standing pose) drives the torso. The legs follow the plant's
    kinematic rule, each mass midway between its commanded foot and the torso
    the MPC predicts, through a :class:`ReferenceFollower`, whatever the model;
    ``free_legs`` (the paper's MATLAB plant) drives them instead by the free
    three-mass model's own jerks.
    """

    def __init__(self, model: LinearModel, plan: GaitPlan, dt: float):
        self.model = model
        self.free_legs = model.leg_indices is not None
        self._follower = ReferenceFollower(dt)
        self._legs = np.zeros((2, 2, 3))  # (side, plane, derivative)
        self._legs[:, :, 0] = plan.sample(np.array([0.0])).leg_masses[0]

    def command(self, cycle: CycleSolution) -> tuple[np.ndarray, np.ndarray]:
        """The plant's jerks (2, 3), twice (they are the command)."""
        first_input, solutions = cycle.first_input, cycle.solutions
        jerks = left_torso_right_jerks(self.model, first_input, cycle.stance)
        if self.free_legs:
            return jerks, jerks
        t = self.model.torso_index
        torso = np.stack([s.predicted_states[:, 3 * t] for s in solutions])  # (plane, N_p)
        feet = cycle.feet.transpose(1, 2, 0)  # (side, plane, N_p): np.moveaxis(feet, 0, -1)
        leg_jerks = self._follower.jerk(self._legs, 0.5 * (feet + torso))  # (side, plane)
        self._legs = self._follower.step(self._legs, leg_jerks)
        jerks[:, 0], jerks[:, 2] = leg_jerks[0], leg_jerks[1]
        return jerks, jerks


def _after(sample: GaitSample, k: int, n: int) -> GaitSample:
    """The ``n`` samples after sample ``k`` (the horizon)."""
    return GaitSample(**{f: getattr(sample, f)[k + 1:k + 1 + n]
                         for f in GaitSample.__dataclass_fields__})


def _heading(sample: GaitSample) -> np.ndarray:
    """The plan's heading at each sample, (N,) [rad]: the mean of the feet's."""
    return mean_yaw(sample.foot_yaws)


class WalkingFramework:
    """The walking controller of Fig. 2 for one model and one gait plan."""

    def __init__(self, model: LinearModel, plan: GaitPlan, settings: FrameworkSettings,
                 command: CommandStrategy | None = None,
                 initial_measurement: np.ndarray | None = None,
                 decide_landing: bool = False):
        """Build the MPC and the estimator and start standing at the plan's start.

        Args:
            model: The controller's model (LIPM, bound or free three-mass).
            plan: Footsteps in time.
            settings: Shared settings.
            command: How the solution becomes the backend's command (default:
                :class:`PlantCommand`, the model plant's jerks).
            initial_measurement: Measurements at t = 0 (left leg, torso, right
                leg, ZMP per plane, (2, 4) [m]) to start the estimate from, at
                rest; by default the plan's references at t = 0.
            decide_landing: The MPC also decides where the swing foot lands (the
                bound three-mass model only: the paper's realization).
        """
        if decide_landing and not isinstance(model, BoundThreeMass):
            raise ModelDefinitionError("only the bound three-mass model decides landings")
        self.model, self.plan, self.settings = model, plan, settings
        self.decide_landing = decide_landing
        dt = settings.control_dt
        plan.cache_on_grid(dt)  # the horizon is sampled on the control grid every cycle
        self.command = PlantCommand(model, plan, dt) if command is None else command
        self.mpc = WalkingMpc(model, dt, settings.mpc)
        self._uses_horizon = bool(getattr(self.command, "uses_horizon", True))
        self.mpc.predict_states = self._uses_horizon
        self.state_machine = WalkingStateMachine(plan.timings, plan.n_steps)
        self._walk_from = plan.phases[1].t_start if len(plan.phases) > 1 else np.inf
        self._bound = isinstance(model, BoundThreeMass)
        self._free = model.leg_indices is not None
        now = plan.sample(np.array([0.0]))
        self._stance = int(now.stance_side[0])
        x0 = np.zeros((2, model.state_dim))
        if initial_measurement is None:
            x0[:, 0::3] = self._mass_positions(now, 0).T
        else:
            x0[:, 0::3] = self._model_measurements(
                np.asarray(initial_measurement, dtype=float), np.zeros(2)
            )[:, :len(model.mass_names)]
        self.estimator = KalmanEstimator(
            self.mpc.discrete, self.measurement_matrix(), settings.estimator, x0)
        self._executed = np.zeros((2, model.input_dim))
        N = settings.mpc.horizon
        self._grid = dt * np.arange(-1, N + 2)  # one sample either side, for e''
        self._swing = SwingCorrection()
        self._landed_step = -1
        self._first = True
        self._zmp_row = model.output_names.index("zmp")
        self._no_offset = np.zeros((N + 1, 2))
        self._no_offset.setflags(write=False)
        self._unbounded = tuple(np.full(N, v) for v in (-np.inf, np.inf))
        for a in self._unbounded:
            a.setflags(write=False)
        # what depends on the plan alone is cached with it: the heading, and e of
        # the bound legs
        self._derived: tuple[str, ...] = ("heading",)
        plan.add_derived("heading", _heading)
        if self._bound:
            self._gains = (model.foot_gain(0), model.foot_gain(1))
            self._derived += (f"known_legs:{id(self)}",)
            plan.add_derived(self._derived[1], lambda sample: model.known_legs(
                sample.feet[:, :, :2], sample.foot_yaws, mean_yaw(sample.foot_yaws)))

    # --- planning -------------------------------------------------------------------

    def replan(self, time: float, first: int, footsteps: list[Footstep]) -> None:
        """The dynamic planner's new footsteps from index ``first`` on (Fig. 2).

        Only footsteps beyond what the MPC previews may change: ``first`` must
        come after the landing of the step in force at the horizon's end.

        Args:
            time: Now [s].
            first: Index in ``plan.footsteps`` of the first replaced footstep.
            footsteps: Its replacements (and all footsteps after them).

        Raises:
            PlanningError: ``first`` within the previewed footsteps.
        """
        seen = self.preview_footsteps(time)
        if first <= seen:
            raise PlanningError(f"at t = {time:.2f} s the MPC previews footsteps up to "
                                f"index {seen}; cannot replan from {first}")
        before = self.plan.n_steps
        self.plan.replace_footsteps(first, footsteps)
        self.state_machine.steps_remaining += self.plan.n_steps - before

    def preview_footsteps(self, time: float) -> int:
        """Index of the last footstep the MPC previews at ``time``."""
        return self.plan.phase_at(time + self._grid[-2]).step + 2

    def _land(self, time: float) -> None:
        """At a touchdown, the landed footstep where the command landed the foot
        (the plan's heading kept; the later footholds unchanged)."""
        phase = self.plan.phase_at(time)
        if phase.state is not WalkState.DOUBLE_SUPPORT or phase.step == self._landed_step:
            return
        self._landed_step = phase.step
        index = phase.step + 2  # the footstep that just landed
        shift = self._swing.state[:, 0].copy()
        self._swing.lift_off(-1)  # the correction is in the plan from now on
        if not np.any(shift):
            return
        f = self.plan.footsteps[index]
        self._move_landed(index, f.x + shift[0], f.y + shift[1])

    def delay_lift_off(self, time: float, delay: float) -> None:
        """The swing of the single support in force at ``time`` (the one that
        starts at ``time``, at its first cycle) lifts off ``delay`` [s] after the
        phase's start: the plan re-timed (:meth:`GaitPlan.delay_lift_off`: a
        longer single support, later phases after it) and the state machine told,
        so that the MPC previews the later lift-off and landing.

        Raises:
            ModelDefinitionError: see :meth:`GaitPlan.delay_lift_off`.
        """
        self.state_machine.delay_lift_off(self.plan.delay_lift_off(time, delay))

    def land_measured(self, time: float, sole: np.ndarray) -> None:
        """In double support, the landed footstep where the sensors measured the sole.

        Leg odometry: ``sole`` (2,) [m] is the landed sole centre in the plan frame
        (the encoders' leg chain from the support foot's planned footstep). The
        plan's heading is kept and the later footholds stay where the planner
        wants them, so the next step makes up for a landing short or aside.

        Raises:
            PlanningError: ``time`` not in the double support of a step.
        """
        phase = self.plan.phase_at(time)
        if phase.state is not WalkState.DOUBLE_SUPPORT or phase.step < 0:
            raise PlanningError(f"at t = {time:.2f} s no footstep has just landed")
        self._move_landed(phase.step + 2, float(sole[0]), float(sole[1]))

    def _move_landed(self, index: int, x: float, y: float) -> None:
        """Footstep ``index`` moved to (x, y) [m], its heading and the later ones kept."""
        f = self.plan.footsteps[index]
        landed = Footstep(x, y, f.yaw, f.side)
        self.plan.replace_footsteps(index, [landed, *self.plan.footsteps[index + 1:]])

    # --- estimation -----------------------------------------------------------------

    def measurement_matrix(self) -> np.ndarray:
        """What the estimator measures: every mass position of the model's state,
        then the ZMP if ``estimator.measure_zmp``.

        The same rule for every model: the free three-mass model measures its
        three masses, the LIPM its one (the COM), the bound three-mass model its
        torso; the ZMP is measured less the legs' known part.
        """
        n_masses = len(self.model.mass_names)
        rows = [np.kron(np.eye(n_masses), [1.0, 0.0, 0.0])]  # (n_masses, n)
        if self.settings.estimator.measure_zmp:
            rows.append(self.mpc.discrete.C_d[self.model.output_names.index("zmp")])
        return np.vstack(rows)

    def initial_plant_positions(self) -> np.ndarray:
        """Where the plant's masses (left, torso, right) stand at t = 0, (3, 2) [m]."""
        now = self.plan.sample(np.array([0.0]))
        return np.stack([now.leg_masses[0, 0], now.hip[0], now.leg_masses[0, 1]])

    def _mass_positions(self, sample: GaitSample, k: int) -> np.ndarray:
        """Model-order mass references at sample k, of shape (n_masses, 2)."""
        if not self._free:
            return sample.hip[k][None]
        stance, swing = by_stance(self._stance, *sample.leg_masses[k])
        return np.array([stance, sample.hip[k], swing])

    def _model_measurements(self, measured: np.ndarray, zmp_offset: np.ndarray
                            ) -> np.ndarray:
        """Plant measurements (left, torso, right, ZMP) in the estimator's order, the
        ZMP less the legs' known part."""
        zmp = [3] if self.settings.estimator.measure_zmp else []
        y = measured.copy()
        y[:, 3] -= zmp_offset
        if not self._free:
            return y[:, [1, *zmp]]
        stance, swing = by_stance(self._stance, 0, 2)  # y: (left, torso, right, ZMP)
        return y[:, [stance, 1, swing, *zmp]]

    # --- the cycle ------------------------------------------------------------------

    def step(self, time: float, measured: np.ndarray) -> tuple[Any, Telemetry]:
        """Run one control cycle.

        Args:
            time: Current time [s].
            measured: Plant measurements per plane (left leg, torso, right leg,
                ZMP), of shape (2, 4) [m]; the torso column is the model's torso
                mass (the LIPM's: its COM).

        Returns:
            The command strategy's command (by default the jerks for the plant's
            masses (left, torso, right) per plane, of shape (2, 3) [m/s^3]), and
            the cycle's telemetry.
        """
        dt = self.settings.control_dt
        if not self._first:
            self.state_machine.advance(dt, time >= self._walk_from - 1e-9)
        self._first = False
        phase = self.plan.phase_at(time)
        if self.state_machine.state is not phase.state:
            raise AssertionError(
                f"state machine in {self.state_machine.state.name} but plan in "
                f"{phase.state.name} at t = {time:.3f} s")
        self._land(time)
        phase = self.plan.phase_at(time)
        self.estimator.predict(self._executed)
        sample, (headings, *derived) = self.plan.window(time + self._grid, *self._derived)
        horizon = _after(sample, 1, self.settings.mpc.horizon)
        stance = int(sample.stance_side[1])  # sample 1 is now
        if stance != self._stance:  # touchdown: the legs swap roles
            self.estimator.permute(self.model.swap_legs())
            self._stance = stance
        swing, remaining = self._swing_now(phase, time)
        heading = float(headings[1])  # mean_yaw(now's foot yaws)
        to_mpc, to_plan = rot2(-heading), rot2(heading)  # the MPC's frame and back
        footprint = (self._footprint(self.plan.footsteps[phase.step + 2], heading)
                     if phase.step >= 0 else None)
        legs, offset, landing = self._known_legs(sample, derived, phase.step, swing,
                                                 remaining, heading, to_mpc, footprint)
        y = self._model_measurements(measured, offset[0])
        estimate = self.estimator.correct(y)

        references, bounds = self._references(horizon, offset[1:], phase.step, phase.state,
                                              heading, to_mpc, footprint)
        turned = _turn(-heading, estimate, to_mpc)  # the state in the MPC's frame
        solved = [self.mpc.solve(p, turned[p], references[p],
                                 None if landing is None else landing[p])
                  for p in (0, 1)]
        back, solutions = self._turned_back(solved, heading, to_plan)
        if landing is not None:
            self._swing.target = _turn(heading, [s.landing for s in solved], to_plan)
        first_input = back["first_input"].copy()
        correction = FootCorrection(swing, self._swing.state.copy(),
                                    self._swing.target.copy(), remaining)
        feet_cmd = (horizon.feet[:, :, :2] + correction.at(self._grid[2:-1])
                    if self._uses_horizon else None)
        command, mass_jerks = self.command.command(CycleSolution(
            time, self._stance, estimate, first_input, solutions, horizon, feet_cmd,
            correction))
        self._executed = first_input  # the waist follows the model's torso (or COM)
        if swing is not None:
            self._swing.advance(remaining, dt)
        telemetry = self._telemetry(time, phase, sample, y, estimate, references, bounds,
                                    back, solutions, first_input, mass_jerks, legs, offset,
                                    heading, to_plan)
        return command, telemetry

    @staticmethod
    def _turned_back(solved: list[MpcSolution], heading: float, rotation: np.ndarray
                     ) -> tuple[dict[str, np.ndarray], list[MpcSolution]]:
        """Both planes' solutions from the MPC's frame back to the plan's: the turned
        arrays stacked by plane, and the solutions."""
        fields = ["jerks", "first_input", "predicted_outputs"]
        if solved[0].predicted_states is not None:
            fields.append("predicted_states")
        back = {f: _turn(heading, np.array([getattr(s, f) for s in solved]), rotation)
                for f in fields}
        states = back.get("predicted_states", (None, None))
        return back, [MpcSolution(
            jerks=back["jerks"][p], first_input=back["first_input"][p],
            predicted_outputs=back["predicted_outputs"][p], predicted_states=states[p],
            slack=s.slack, found=s.found, iterations=s.iterations,
            solve_time_s=s.solve_time_s, landing=s.landing)
            for p, s in enumerate(solved)]

    def _swing_now(self, phase, time: float) -> tuple[int | None, float]:
        """The swinging foot (if a landing is decided) and the time to its landing."""
        if not (self.decide_landing and phase.state is WalkState.SINGLE_SUPPORT):
            return None, 0.0
        if self._swing.step != phase.step:
            self._swing.lift_off(phase.step)
        remaining = phase.t_start + phase.duration - time
        return side_index(phase.other.side), float(max(remaining, 0.0))

    def _known_legs(self, sample: GaitSample, derived: tuple[np.ndarray, ...], step: int,
                    swing: int | None, remaining: float, heading: float,
                    to_mpc: np.ndarray, footprint: np.ndarray | None
                    ) -> tuple[np.ndarray | None, np.ndarray, list[LandingDecision] | None]:
        """The bound legs over ``now, horizon``: their ``e`` (N_p + 1, 2, 2), the ZMP's
        known part (N_p + 1, 2), plan frame, and, when deciding, each plane's landing
        decision in the MPC's frame (turned by ``heading``, ``to_mpc`` its rotation).

        ``sample`` holds the plan one sample before now to one past the horizon
        (central differences give ``e''``), ``derived`` the plan's cached ``e`` of
        those samples; ``footprint`` is :meth:`_footprint` of the landing foot. Zero
        offsets for the other models.
        """
        if not self._bound:
            return None, self._no_offset, None
        dt = self.settings.control_dt
        model: BoundThreeMass = self.model
        known = derived[0]  # model.known_legs(soles, yaws, mean_yaw(yaws)) of the sample
        known_acc = second_difference(known, dt)
        known = known[1:-1]
        offset = model.zmp_offset(known, known_acc)
        if swing is None:
            return known, offset, None
        ahead = self._grid[1:-1]  # now and the horizon's samples, from now
        k, k_acc = self._gains[swing]
        samples = int(round(remaining / dt))
        deciding = samples >= LANDING_MIN_SAMPLES
        if deciding:
            free, basis = min_jerk(self._swing.state, remaining, ahead)
            foot = free
            free = _turn(-heading, free.transpose(1, 0, 2), to_mpc)  # (plane, N_p + 1, 3)
        else:
            foot = self._swing.trajectory(remaining, ahead)
        offset = offset + k * foot[..., 0] - k_acc * foot[..., 2]
        known = known.copy()
        known[:, swing] += 0.5 * foot[..., 0]
        if not deciding:
            return known, offset, None
        # What one metre of D does: the swing foot follows the quintic to it, and the
        # replan from the landing moves the landed footstep, so the ZMP reference and
        # its box move with it until the next step (the plan's shift response); the
        # ZMP rows see the legs' motion less the reference's.
        feet, zmp = self.plan.shift_response(sample.times, step + 2)
        other = 1 - swing
        other_acc = second_difference(feet[:, other], dt)
        w = k * basis[1:, 0] - k_acc * basis[1:, 2]
        w += self._gains[other][0] * feet[2:-1, other]
        w -= self._gains[other][1] * other_acc[1:]
        gain = w - zmp[2:-1]
        half = footprint
        legs = 0.5 * np.array([feet[2:-1, other], basis[1:, 0]])  # (stance, swing)
        decisions = [LandingDecision(
            samples=samples, zmp_gain=gain, leg_basis=legs,
            leg_free=np.array([np.zeros(len(gain)), 0.5 * free[p, 1:, 0]]),
            lower=-half[p], upper=half[p])
            for p in (0, 1)]
        return known, offset, decisions

    def _footprint(self, foot: Footstep, heading: float) -> np.ndarray:
        """Half-sizes (2,) [m] of eq. (11)'s box in the MPC's frame: the foot's centre
        lands on its planned footprint (the axis-aligned box inside the sole).

        That is ``0.5 (box[1] - box[0])`` of ``inner_box`` of the foot turned by
        ``-heading`` about its centre, which is exactly its half sizes ``(t a, t
        b)``, computed here on floats (libm's cos and sin are numpy's)."""
        a, b = 0.5 * 1.0 * self.plan.foot.length, 0.5 * 1.0 * self.plan.foot.width
        yaw = foot.yaw - heading
        c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
        t = min(a / (a * c + b * s), b / (a * s + b * c))
        return np.array([t * a, t * b])

    def _references(self, horizon: GaitSample, offset: np.ndarray, step: int,
                    state: WalkState, heading: float, to_mpc: np.ndarray,
                    footprint: np.ndarray | None
                    ) -> tuple[list[PlaneReferences], tuple[np.ndarray, ...]]:
        """Each plane's references and bounds in the MPC's frame, the ZMP's less its
        known part; and the ZMP bounds (lower, upper) and the known part, each (2,
        N_p), MPC frame."""
        shift = _turn(-heading, offset.T, to_mpc)  # the known part, in the MPC's frame
        zmp = _turn(-heading, (horizon.zmp - offset).T, to_mpc)  # (plane, N_p)
        lower, upper = self.plan.zmp_boxes(horizon.times, heading)
        lower = lower.T - shift
        upper = upper.T - shift
        legs = None
        if self._free:  # the plan's leg masses, midway between each foot and the hip
            legs = _turn(-heading, horizon.leg_masses.transpose(2, 0, 1), to_mpc)
        return [self._plane_references(zmp[p], lower[p], upper[p],
                                       None if legs is None else legs[p], horizon, step,
                                       state, footprint[p] if step >= 0 else 0.0)
                for p in (0, 1)], (lower, upper, shift)

    def _plane_references(
        self, zmp: np.ndarray, lower: np.ndarray, upper: np.ndarray, legs: np.ndarray | None,
        horizon: GaitSample, step: int, state: WalkState, footprint: float
    ) -> PlaneReferences:
        """One plane's references and bounds (MPC frame)."""
        columns = {"zmp": zmp}
        if legs is not None:
            columns["stance"], columns["swing"] = by_stance(self._stance, legs[:, 0], legs[:, 1])
        # np.stack(..., axis=1): the same values, C order
        outputs = np.array([columns[name] for name in self.model.output_names]).T.copy()
        if "swing" not in columns:  # no swing output: nothing reads these bounds
            swing_lower, swing_upper = self._unbounded
        else:
            swing_lower = np.full(outputs.shape[0], -np.inf)
            swing_upper = np.full(outputs.shape[0], np.inf)
        if "swing" in columns and state is WalkState.SINGLE_SUPPORT:
            landing = np.flatnonzero((horizon.step == step)
                                     & (horizon.state == _DOUBLE_SUPPORT))
            # eq. (11): the swing mass lands within reach; the mass moves half as
            # far as its foot, whose centre must land on its planned footprint.
            if landing.size and landing[0] >= LANDING_MIN_SAMPLES:
                j = landing[0]
                swing_lower[j] = columns["swing"][j] - 0.5 * footprint
                swing_upper[j] = columns["swing"][j] + 0.5 * footprint
        return PlaneReferences(outputs=outputs, zmp_lower=lower, zmp_upper=upper,
                               swing_lower=swing_lower, swing_upper=swing_upper)

    def _telemetry(self, time, phase, sample, y, estimate, references, bounds, back,
                   solutions, first_input, mass_jerks, legs, offset, heading,
                   to_plan) -> Telemetry:
        """The cycle's telemetry (``sample``: the plan from one sample before now)."""
        C = self.mpc.discrete.C_d
        zmp_row = self._zmp_row
        sol: list[MpcSolution] = solutions
        predicted = back["predicted_outputs"].copy()
        predicted[:, :, zmp_row] += offset[1:].T
        plan_refs = _turn(heading, np.array([r.outputs for r in references]), to_plan)
        plan_refs[:, :, zmp_row] += offset[1:].T
        lower, upper, shift = bounds  # shift: the known part, in the MPC's frame
        positions = estimate[:, 0::3].T  # (n_masses, 2), model order
        if self._bound:
            leg = self.model.legs(positions[0][None], legs[:1])[0]  # (2, 2)
            masses = np.array([leg[0], positions[0], leg[1]])
        elif self._free:
            left, right = by_stance(self._stance, 0, 2)  # positions: (stance, torso, swing)
            masses = positions[[left, 1, right]]
        else:
            masses = positions
        return Telemetry(
            time=time, state=phase.state, step=phase.step, stance_side=self._stance,
            measured=y, estimate=estimate.copy(),
            references=plan_refs,
            zmp_lower=lower + shift,
            zmp_upper=upper + shift,
            predicted_outputs=predicted,
            first_input=first_input, mass_jerks=mass_jerks,
            slack=np.array([s.slack for s in sol]),
            iterations=np.array([s.iterations for s in sol]),
            solve_time_s=np.array([s.solve_time_s for s in sol]),
            zmp_reference=sample.zmp[1].copy(), hip_reference=sample.hip[1].copy(),
            estimated_zmp=estimate @ C[zmp_row] + offset[0],
            estimated_masses=masses.copy(),
            zmp_offset=offset[0].copy(),
            landing_correction=self._swing.target.copy(),
            mpc_frame_yaw=heading,
        )
