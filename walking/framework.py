"""One control cycle of Fig. 2: state machine -> planner -> estimator + MPC -> command.

:class:`WalkingFramework` is shared by both models and both backends. The cycle
(state machine, planner, estimator, MPC) is the same code everywhere; what the
MPC's solution becomes is a small :class:`CommandStrategy` per backend:

- :class:`MassJerkCommand` (the model plant, the default): the three-mass MPC plans
  all three masses and its jerks drive them. The LIPM baseline plans one mass, the
  COM, which the paper puts at the middle of the hip, so its jerk drives the torso,
  while the legs go where the feet and the hip put them (a
  :class:`ReferenceFollower` on the leg-mass references of Sect. 4.3, the model
  plant's stand-in for inverse kinematics).
- ``walking.humanoid.command.WaistFeetCommand`` (the MuJoCo humanoid): the model's
  torso (or COM) trajectory becomes a waist target, the plan's feet become foot
  targets, and the IK turns both into joints.

A strategy also says where the leg masses of Sect. 4.3 are for its robot (on the
model plant the midpoints of foot and hip; on a humanoid wherever its legs'
centres of mass are), since the three-mass MPC tracks them.

The framework never imports a simulator or a recorder: it takes measurements and
returns a command and a :class:`Telemetry` record of everything it computed.
"""

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from walking.control.estimator import EstimatorSettings, KalmanEstimator
from walking.control.follower import ReferenceFollower
from walking.control.mpc import MpcSettings, MpcSolution, PlaneReferences, WalkingMpc
from walking.exceptions import PlanningError
from walking.models.linear_model import LinearModel
from walking.planning.footsteps import Footstep
from walking.planning.gait import GaitPlan, GaitSample
from walking.state_machine import WalkingStateMachine, WalkState

#: The landing box of eq. (11) is imposed only on landings at least this many
#: samples ahead.
LANDING_MIN_SAMPLES = 3


@dataclass(frozen=True)
class FrameworkSettings:
    """Settings shared by both models.

    Attributes:
        control_dt: Control period T_s [s].
        mpc: MPC horizon, weights and solver.
        estimator: Noise model of the Kalman filter.
        landing_tolerance_m: Half-size of the reachable box of eq. (11) around the
            planned landing of the swing-leg mass [m].
    """

    control_dt: float = 0.02
    mpc: MpcSettings = MpcSettings()
    estimator: EstimatorSettings = EstimatorSettings()
    landing_tolerance_m: float = 0.1


@dataclass(frozen=True)
class Telemetry:
    """Everything one control cycle computed (arrays per plane: x then y).

    Attributes:
        time: Cycle time [s].
        state: Walking state.
        step: Step index (-1 before the first step).
        stance_side: Support foot (0 left, 1 right).
        measured: Measurements the estimator used, of shape (2, p) [m].
        estimate: Estimated state after correction, of shape (2, n).
        references: Model-output references over the horizon, (2, N_p, p) [m].
        zmp_lower: ZMP bounds over the horizon, of shape (2, N_p) [m].
        zmp_upper: Likewise.
        predicted_outputs: The MPC's predicted outputs, of shape (2, N_p, p) [m].
        first_input: The model input applied, of shape (2, m) [m/s^3].
        mass_jerks: Jerks sent to the plant (left, torso, right), of shape (2, 3).
        slack: ZMP-constraint slack per plane, of shape (2,) [m].
        iterations: Solver iterations per plane, of shape (2,).
        solve_time_s: MPC wall time per plane, of shape (2,) [s].
        zmp_reference: ZMP reference now, of shape (2,) [m].
        hip_reference: Hip reference now, of shape (2,) [m].
        estimated_zmp: ZMP of the estimated state, of shape (2,) [m].
        estimated_masses: Estimated mass positions in model order, (n_masses, 2) [m].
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
    """

    time: float
    stance: int
    estimate: np.ndarray
    first_input: np.ndarray
    solutions: list[MpcSolution]
    horizon: GaitSample


class CommandStrategy(Protocol):
    """How the model's solution becomes a backend's command (one per backend)."""

    def leg_references(self, sample: GaitSample) -> np.ndarray:
        """Leg-mass references (left, right) at the sample's times, (N, 2, 2) [m]."""
        ...

    def command(self, cycle: CycleSolution) -> tuple[Any, np.ndarray]:
        """The backend's command, and the jerks it amounts to for the masses (left,
        torso, right) per plane, of shape (2, 3) [m/s^3] (zero where none)."""
        ...


class MassJerkCommand:
    """The model plant's command: one jerk per plant mass (left, torso, right).

    The three-mass model's jerks drive its masses directly. The LIPM's one jerk
    drives the torso, and each leg mass follows the midpoint of its foot and the
    LIPM's predicted hip (Sect. 4.3 with the paper's COM-at-hip assumption).
    """

    def __init__(self, model: LinearModel, plan: GaitPlan, dt: float):
        self.model = model
        self._follower = None
        if model.leg_indices is None:  # legs move kinematically: follow their references
            self._follower = ReferenceFollower(dt)
            self._legs = np.zeros((2, 2, 3))  # (side, plane, derivative)
            self._legs[:, :, 0] = plan.sample(np.array([0.0])).leg_masses[0]

    def leg_references(self, sample: GaitSample) -> np.ndarray:
        """The plan's leg masses: midway between each foot and the hip."""
        return sample.leg_masses

    def command(self, cycle: CycleSolution) -> tuple[np.ndarray, np.ndarray]:
        """The plant's jerks (2, 3), twice (they are the command)."""
        first_input, horizon, solutions = cycle.first_input, cycle.horizon, cycle.solutions
        jerks = np.zeros((2, 3))
        left, right = (0, 2) if cycle.stance == 0 else (2, 0)
        if self.model.leg_indices is not None:
            stance, swing = self.model.leg_indices
            jerks[:, left] = first_input[:, stance]
            jerks[:, right] = first_input[:, swing]
            jerks[:, 1] = first_input[:, self.model.torso_index]
            return jerks, jerks
        jerks[:, 1] = first_input[:, self.model.torso_index]
        # Each leg's mass midway between its foot and the hip, which is where the
        # LIPM's planned COM goes (Sect. 4.3 with the paper's COM-at-hip assumption).
        hip = np.stack([s.predicted_states[:, 0] for s in solutions])  # (plane, N_p)
        feet = np.moveaxis(horizon.feet[:, :, :2], 0, -1)  # (side, plane, N_p)
        reference = 0.5 * (feet + hip)
        leg_jerks = self._follower.jerk(self._legs, reference)  # (side, plane)
        self._legs = self._follower.step(self._legs, leg_jerks)
        jerks[:, 0], jerks[:, 2] = leg_jerks[0], leg_jerks[1]
        return jerks, jerks


def _split(sample: GaitSample, k: int) -> tuple[GaitSample, GaitSample]:
    """The first ``k`` samples and the rest, as two samples."""
    fields = GaitSample.__dataclass_fields__
    return (GaitSample(**{f: getattr(sample, f)[:k] for f in fields}),
            GaitSample(**{f: getattr(sample, f)[k:] for f in fields}))


class WalkingFramework:
    """The walking controller of Fig. 2 for one model and one gait plan."""

    def __init__(self, model: LinearModel, plan: GaitPlan, settings: FrameworkSettings,
                 command: CommandStrategy | None = None,
                 initial_measurement: np.ndarray | None = None):
        """Build the MPC and the estimator and start standing at the plan's start.

        Args:
            model: The controller's model (three-mass or LIPM).
            plan: Footsteps in time.
            settings: Shared settings.
            command: How the solution becomes the backend's command (default:
                :class:`MassJerkCommand`, the model plant's jerks).
            initial_measurement: Measurements at t = 0 (left leg, torso, right
                leg, ZMP per plane, (2, 4) [m]) to start the estimate from, at
                rest; by default the plan's references at t = 0.
        """
        self.model, self.plan, self.settings = model, plan, settings
        dt = settings.control_dt
        plan.cache_on_grid(dt)  # the horizon is sampled on the control grid every cycle
        self.command = MassJerkCommand(model, plan, dt) if command is None else command
        self.mpc = WalkingMpc(model, dt, settings.mpc)
        self.state_machine = WalkingStateMachine(plan.timings, plan.n_steps)
        self._walk_from = plan.phases[1].t_start if len(plan.phases) > 1 else np.inf
        now = plan.sample(np.array([0.0]))
        self._stance = int(now.stance_side[0])
        x0 = np.zeros((2, model.state_dim))
        n_masses = len(model.mass_names)
        if initial_measurement is None:
            x0[:, 0::3] = self._mass_positions(now, 0).T
        else:
            x0[:, 0::3] = self._model_measurements(
                np.asarray(initial_measurement, dtype=float))[:, :n_masses]
        self.estimator = KalmanEstimator(
            self.mpc.discrete, self.measurement_matrix(), settings.estimator, x0)
        self._last_input = np.zeros((2, model.input_dim))
        self._horizon_offsets = dt * np.arange(1, settings.mpc.horizon + 1)
        self._first = True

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
        return self.plan.phase_at(time + self._horizon_offsets[-1]).step + 2

    def measurement_matrix(self) -> np.ndarray:
        """What the estimator measures: every mass position of the model, then the
        ZMP if ``estimator.measure_zmp``.

        The same rule for both models: the three-mass model measures its three
        masses, the LIPM its one (the hip, where the paper puts the COM).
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
        if self.model.leg_indices is None:
            return sample.hip[k][None]
        legs = self.command.leg_references(sample)[k]
        return np.stack([legs[self._stance], sample.hip[k], legs[1 - self._stance]])

    def step(self, time: float, measured: np.ndarray) -> tuple[Any, Telemetry]:
        """Run one control cycle.

        Args:
            time: Current time [s].
            measured: Plant measurements per plane (left leg, torso, right leg,
                ZMP), of shape (2, 4) [m].

        Returns:
            The command strategy's command (by default the jerks for the plant's
            masses (left, torso, right) per plane, of shape (2, 3) [m/s^3]), and
            the cycle's telemetry.
        """
        if not self._first:
            self.state_machine.advance(self.settings.control_dt, time >= self._walk_from - 1e-9)
        self._first = False
        phase = self.plan.phase_at(time)
        if self.state_machine.state is not phase.state:
            raise AssertionError(
                f"state machine in {self.state_machine.state.name} but plan in "
                f"{phase.state.name} at t = {time:.3f} s")
        self.estimator.predict(self._last_input)
        both = self.plan.sample(np.concatenate([[time], time + self._horizon_offsets]))
        now, horizon = _split(both, 1)
        stance = int(now.stance_side[0])
        if stance != self._stance:  # touchdown: the legs swap roles
            self.estimator.permute(self.model.swap_legs())
            self._stance = stance
        y = self._model_measurements(measured)
        estimate = self.estimator.correct(y)

        legs = (self.command.leg_references(horizon) if self.model.leg_indices is not None
                else None)
        references = [self._plane_references(horizon, legs, phase.step, phase.state, p)
                      for p in (0, 1)]
        solutions = [self.mpc.solve(p, estimate[p], references[p]) for p in (0, 1)]
        first_input = np.stack([s.first_input for s in solutions])
        self._last_input = first_input
        command, mass_jerks = self.command.command(CycleSolution(
            time, self._stance, estimate, first_input, solutions, horizon))
        telemetry = self._telemetry(time, phase, now, y, estimate, references, solutions,
                                    first_input, mass_jerks)
        return command, telemetry

    def _model_measurements(self, measured: np.ndarray) -> np.ndarray:
        """Plant measurements (left, torso, right, ZMP) in the estimator's order."""
        zmp = [3] if self.settings.estimator.measure_zmp else []
        if self.model.leg_indices is None:
            return measured[:, [1, *zmp]]
        stance, swing = (0, 2) if self._stance == 0 else (2, 0)
        return measured[:, [stance, 1, swing, *zmp]]

    def _plane_references(
        self, horizon: GaitSample, legs: np.ndarray | None, step: int, state: WalkState,
        plane: int
    ) -> PlaneReferences:
        columns = {"zmp": horizon.zmp[:, plane]}
        if legs is not None:
            columns["stance"] = legs[:, self._stance, plane]
            columns["swing"] = legs[:, 1 - self._stance, plane]
        outputs = np.stack([columns[name] for name in self.model.output_names], axis=1)
        swing_lower = np.full(outputs.shape[0], -np.inf)
        swing_upper = np.full(outputs.shape[0], np.inf)
        if "swing" in columns and state is WalkState.SINGLE_SUPPORT:
            landing = np.flatnonzero((horizon.step == step)
                                     & (horizon.state == WalkState.DOUBLE_SUPPORT))
            # eq. (11): where the swing leg lands, within reach. A landing in the
            # next samples is already fixed by the leg's state (its jerk moves it
            # by T^3/6 per m/s^3), so the row would only be ill-conditioned.
            if landing.size and landing[0] >= LANDING_MIN_SAMPLES:
                j, tol = landing[0], self.settings.landing_tolerance_m
                swing_lower[j] = columns["swing"][j] - tol
                swing_upper[j] = columns["swing"][j] + tol
        return PlaneReferences(
            outputs=outputs,
            zmp_lower=horizon.zmp_lower[:, plane],
            zmp_upper=horizon.zmp_upper[:, plane],
            swing_lower=swing_lower,
            swing_upper=swing_upper,
        )

    def _telemetry(self, time, phase, now, y, estimate, references, solutions,
                   first_input, mass_jerks) -> Telemetry:
        C = self.mpc.discrete.C_d
        zmp_row = self.model.output_names.index("zmp")
        sol: list[MpcSolution] = solutions
        return Telemetry(
            time=time, state=phase.state, step=phase.step, stance_side=self._stance,
            measured=y, estimate=estimate.copy(),
            references=np.stack([r.outputs for r in references]),
            zmp_lower=np.stack([r.zmp_lower for r in references]),
            zmp_upper=np.stack([r.zmp_upper for r in references]),
            predicted_outputs=np.stack([s.predicted_outputs for s in sol]),
            first_input=first_input, mass_jerks=mass_jerks,
            slack=np.array([s.slack for s in sol]),
            iterations=np.array([s.iterations for s in sol]),
            solve_time_s=np.array([s.solve_time_s for s in sol]),
            zmp_reference=now.zmp[0], hip_reference=now.hip[0],
            estimated_zmp=estimate @ C[zmp_row],
            estimated_masses=estimate[:, 0::3].T.copy(),
        )
