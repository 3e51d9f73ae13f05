"""The model plant (Sect. 7.1) as a trial rig: its masses, its plan and its cycle.

:class:`PlantRig` builds the plant, the gait plan and the framework from the
config; the trial loop (:mod:`harness.run.trial`) drives it. Each control cycle
the framework's jerks drive the plant for one control period; the plant's true
ZMP and capture point, against the plan's support and reach polygons, judge a
fall (:class:`~walking.sim.model_plant.FallCriterion`).
"""

from pathlib import Path

import numpy as np

from harness.config.scenarios import footsteps
from harness.config.schema import Experiment
from harness.log.plant_log import PlantLog
from harness.log.provenance import provenance
from harness.run.controller import build_controller, framework_settings
from harness.run.metrics import TrialTrace
from harness.run.timing import FRAMEWORK, NO_CLOCK, PHYSICS, QP, RECORDING, TRUTH, CycleClock
from walking.framework import WalkingFramework
from walking.models import LegBinding, ThreeMassModel
from walking.planning.gait import GaitPlan
from walking.planning.support import distance_outside
from walking.sim.model_plant import FallCriterion, ModelPlant, PlantObservation, Push
from walking.state_machine import PhaseTimings


def plant_model(exp: Experiment) -> ThreeMassModel:
    """The plant's three masses (legs equal: they take turns as stance and swing)."""
    p = exp.plant
    return ThreeMassModel(p.leg_mass_kg, p.torso_mass_kg, p.leg_mass_kg,
                          p.leg_height_m, p.torso_height_m, p.leg_height_m)


def plant_binding(exp: Experiment) -> LegBinding:
    """The model plant as a robot: each leg's mass midway between its foot and the
    torso (the hip), with no offsets."""
    p = exp.plant
    return LegBinding(leg_masses=np.full(2, p.leg_mass_kg),
                      leg_heights=np.full(2, p.leg_height_m),
                      torso_mass=p.torso_mass_kg, torso_height=p.torso_height_m)


def gait_plan(exp: Experiment) -> GaitPlan:
    """Footsteps in time, with the shared gait settings."""
    g = exp.gait
    plant = plant_model(exp)
    com_height = g.com_height_m or float(plant.masses @ plant.heights / plant.total_mass)
    return GaitPlan(
        footsteps(exp),
        PhaseTimings(g.initialize_s, g.single_support_s, g.double_support_s),
        g.foot_geometry(),
        com_height=com_height, t_start=g.start_s)


class PlantRig:
    """The model plant and its framework, driven by :func:`harness.run.trial.run_trial`."""

    def __init__(self, exp: Experiment, clock: CycleClock = NO_CLOCK):
        self.exp, self.clock = exp, clock
        self.plan = gait_plan(exp)
        self.model = plant_model(exp)
        self.total_mass_kg = float(self.model.masses.sum())
        self.trace = TrialTrace()
        self.backend: ModelPlant | None = None
        p = exp.plant
        self._fall = FallCriterion(p.fall.zmp_margin_m, p.fall.capture_margin_m)
        self._dt = exp.controller.control_dt_s

    def open_log(self, path: Path) -> PlantLog:
        """The trial's log (:mod:`harness.log.plant_log`)."""
        self._log = PlantLog(self.exp, path, self.plan, self.model.heights)
        return self._log

    def reset(self, trial_pushes: tuple[Push, ...], log: PlantLog) -> PlantObservation:
        """Build the controller and the plant (its noise seeded by the trial's seed)."""
        exp, p = self.exp, self.exp.plant
        model, decide_landing = build_controller(exp.model, plant_binding(exp), p.free_legs)
        self.framework = WalkingFramework(model, self.plan, framework_settings(exp),
                                          decide_landing=decide_landing)
        self._pushes = trial_pushes
        self.backend = ModelPlant(self.model, p.physics_dt_s, p.noise_std_m, p.noise_clip_m,
                                  trial_pushes, exp.seed)
        log.start(exp, provenance(exp.seed))
        return self.backend.reset(self.framework.initial_plant_positions())

    def control(self, obs: PlantObservation) -> np.ndarray:
        """The framework's jerks (2, 3) from the plant's noisy measurements."""
        jerks, self._telemetry = self.framework.step(obs.time, obs.measured)
        self._estimated_truth = obs.true_positions  # the state the estimate is of
        self.clock.mark(FRAMEWORK)
        self.clock.move(FRAMEWORK, QP, float(self._telemetry.solve_time_s.sum()))
        return jerks

    def step(self, jerks: np.ndarray) -> PlantObservation:
        """The plant driven by the jerks for one control period."""
        obs = self.backend.step(jerks.T, self._dt,
                                sample_every=self.exp.recording.plant_decimation)
        self.clock.mark(PHYSICS)
        return obs

    def judge(self, obs: PlantObservation) -> str | None:
        """Record the cycle; a fall when the true ZMP leaves the support polygon or
        the capture point the reach polygon (:class:`FallCriterion`)."""
        plan, tel, trace = self.plan, self._telemetry, self.trace
        masses = self.model.masses
        now = plan.sample(np.array([obs.time]))
        com = masses @ obs.true_positions / masses.sum()
        outside = distance_outside(obs.true_zmp, plan.support_polygon(obs.time))
        pushed = any(q.start_s <= obs.time < q.start_s + q.duration_s + self._dt
                     for q in self._pushes)
        self.clock.mark(TRUTH)
        self._log.cycle(tel, obs, self.backend.samples, com, outside, bool(obs.force.any()))
        self.clock.mark(RECORDING)
        _append(trace, tel, obs, now, outside, com, masses, self._estimated_truth)
        capture = com + masses @ obs.true_velocities / masses.sum() / plan.omega
        beyond = distance_outside(capture, plan.reach_polygon(obs.time))
        trace.capture_outside.append(beyond)
        return self._fall.reason(outside, beyond, pushed)

    def path(self) -> tuple[np.ndarray, None]:
        """The masses' COM every cycle (the plan frame is the world's); no soles."""
        return np.asarray(self.trace.com), None

    def metrics(self, obs: PlantObservation, fell_at: float | None) -> dict:
        """Nothing beyond the shared metrics."""
        return {}


def _append(trace: TrialTrace, tel, obs, now, outside: float, com: np.ndarray,
            masses: np.ndarray, estimated_truth: np.ndarray) -> None:
    trace.time.append(obs.time)
    trace.zmp.append(obs.true_zmp)
    trace.zmp_reference.append(now.zmp[0])
    trace.zmp_outside.append(outside)
    trace.solve_ms.append(1e3 * float(tel.solve_time_s.sum()))
    trace.slack.append(float(tel.slack.max()))
    truth = np.concatenate([obs.true_positions.T, obs.true_zmp[:, None]], axis=1)
    trace.measurement_error.append(obs.measured - truth)
    trace.com.append(com)
    if len(tel.estimated_masses) == 1:  # the LIPM's one mass is the COM
        truth = (masses @ estimated_truth / masses.sum())[None]
    else:  # (left, torso, right), as the plant's
        truth = estimated_truth
    trace.estimate_error.append(tel.estimated_masses - truth)
