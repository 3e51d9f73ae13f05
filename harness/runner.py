"""Run experiments: build plant and framework from a config, loop, record, measure.

``run_experiment`` writes a run directory::

    runs/<name>/<UTC time>-<model>/
        experiment.toml        the file as given (with overrides applied)
        resolved.json          every setting, defaults included
        metrics.json           the experiment's metrics
        trials/<trial>/        log.mcap, metrics.json, status.json per trial
"""

import datetime as dt
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.config import Experiment, PathScenario, PushSearchScenario
from harness.metrics import TrialTrace, trial_metrics
from harness.recording import McapRecorder
from harness.sweep import bisect_limit
from walking.control.estimator import EstimatorSettings
from walking.control.mpc import MpcSettings, MpcWeights
from walking.framework import FrameworkSettings, WalkingFramework
from walking.models import LipmModel, ThreeMassModel
from walking.planning.astar import plan_path
from walking.planning.footsteps import Footstep, plan_footsteps_along_path, plan_straight_footsteps
from walking.planning.gait import FootGeometry, GaitPlan
from walking.planning.grid_map import OccupancyGrid
from walking.planning.support import distance_outside
from walking.sim.model_plant import PLANT_MASSES, FallCriterion, ModelPlant, Push
from walking.state_machine import PhaseTimings

#: Paper values reported next to ours (Sect. 7.1.3).
PAPER_PUSH_LIMITS_N = {"positive": 435.0, "negative": -395.0}


def plant_model(exp: Experiment) -> ThreeMassModel:
    """The plant's three masses (legs equal: they take turns as stance and swing)."""
    p = exp.plant
    return ThreeMassModel(p.leg_mass_kg, p.torso_mass_kg, p.leg_mass_kg,
                          p.leg_height_m, p.torso_height_m, p.leg_height_m)


def controller_model(exp: Experiment) -> ThreeMassModel | LipmModel:
    """The controller's model: the plant's masses, or the LIPM with its mass and COM height."""
    plant = plant_model(exp)
    if exp.model == "three_mass":
        return plant
    return LipmModel.matching(plant.masses, plant.heights)


def framework_settings(exp: Experiment) -> FrameworkSettings:
    """The walking framework's settings from the config (shared by both models)."""
    c = exp.controller
    mpc = MpcSettings(
        horizon=c.horizon, control_moves=c.control_moves,
        weights=MpcWeights(**c.weights.model_dump()), soft_zmp=c.soft_zmp,
        slack_weight=c.slack_weight, slack_linear_weight=c.slack_linear_weight,
        solver=c.solver)
    e = exp.estimator
    estimator = EstimatorSettings(e.measurement_std_m, e.jerk_std, e.measure_zmp)
    return FrameworkSettings(control_dt=c.control_dt_s, mpc=mpc, estimator=estimator,
                             landing_tolerance_m=c.landing_tolerance_m)


def occupancy_grid(scenario: PathScenario) -> OccupancyGrid:
    """The scenario's grid map with its obstacles inflated."""
    grid = OccupancyGrid(scenario.bounds, scenario.cell_size_m, scenario.inflation)
    for obstacle in scenario.obstacles:
        if obstacle.radius is not None:
            grid.add_disk(obstacle.center, obstacle.radius)
        else:
            grid.add_box(obstacle.center, obstacle.size)
    return grid


def footsteps(exp: Experiment) -> list[Footstep]:
    """The scenario's footsteps: straight ahead, or along the A* path."""
    s, half = exp.scenario, exp.gait.half_width_m
    if isinstance(s, PathScenario):
        g = exp.gait
        clearance = s.clearance_m if s.clearance_m is not None else half + g.foot_width_m
        path = plan_path(occupancy_grid(s).dilated(clearance), s.start, s.goal)
        return plan_footsteps_along_path(path.waypoints, s.step_length_m, half)
    return plan_straight_footsteps(s.n_steps, s.step_length_m, half)


def gait_plan(exp: Experiment) -> GaitPlan:
    """Footsteps in time, with the shared gait settings."""
    g = exp.gait
    plant = plant_model(exp)
    com_height = g.com_height_m or float(plant.masses @ plant.heights / plant.total_mass)
    return GaitPlan(
        footsteps(exp),
        PhaseTimings(g.initialize_s, g.single_support_s, g.double_support_s),
        FootGeometry(g.foot_length_m, g.foot_width_m, g.zmp_scale, g.swing_height_m),
        com_height=com_height, t_start=g.start_s)


@dataclass(frozen=True)
class TrialResult:
    """What a trial leaves behind: its directory and its metrics."""

    directory: Path
    metrics: dict


def _write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def run_trial(
    exp: Experiment, directory: Path, pushes: tuple[Push, ...] = (), end_s: float | None = None
) -> TrialResult:
    """Simulate one trial on the model plant, record it and measure it.

    Args:
        exp: The experiment.
        directory: Trial directory to create (log.mcap, metrics.json, status.json).
        pushes: External forces on the torso.
        end_s: When the trial stops [s]; default: the walk's end plus ``settle_s``.
    """
    directory.mkdir(parents=True, exist_ok=False)
    _write_json(directory / "status.json", {"status": "running"})
    plan = gait_plan(exp)
    model = controller_model(exp)
    framework = WalkingFramework(model, plan, framework_settings(exp))
    p = exp.plant
    plant = ModelPlant(plant_model(exp), p.physics_dt_s, p.noise_std_m, p.noise_clip_m,
                       pushes, exp.seed)
    fall = FallCriterion(p.fall.zmp_margin_m, p.fall.capture_margin_m)
    dt = exp.controller.control_dt_s
    end = plan.end_time + exp.scenario.settle_s if end_s is None else end_s
    masses = plant.masses
    trace, reason, status = TrialTrace(), None, "interrupted"
    with McapRecorder(directory / "log.mcap") as recorder:
        recorder.attach("experiment.json", "application/json",
                        exp.model_dump_json(indent=2).encode())
        for push in pushes:
            recorder.event(push.start_s, f"push {push.force_n} N for {push.duration_s} s")
        obs = plant.reset(framework.initial_plant_positions())
        last_state = None
        try:
            while obs.time < end - 1e-9:
                jerks, tel = framework.step(obs.time, obs.measured)
                estimated_truth = obs.true_positions  # the state the estimate is of
                if tel.state != last_state:
                    recorder.event(obs.time, f"{tel.state.name} (step {tel.step})")
                    last_state = tel.state
                obs = plant.step(jerks.T, dt)
                now = plan.sample(np.array([obs.time]))
                com = masses @ obs.true_positions / masses.sum()
                outside = distance_outside(obs.true_zmp, plan.support_polygon(obs.time))
                _append(trace, tel, obs, now, outside, com, model, estimated_truth)
                recorder.log("/control", tel.time, _control_message(tel))
                recorder.log("/plant", obs.time, {
                    "positions": obs.true_positions, "velocities": obs.true_velocities,
                    "zmp": obs.true_zmp, "com": com, "force": obs.force,
                    "measured": obs.measured, "zmp_outside_m": outside,
                    "masses": list(PLANT_MASSES)})
                pushed = any(q.start_s <= obs.time < q.start_s + q.duration_s + dt
                             for q in pushes)
                capture = com + masses @ obs.true_velocities / masses.sum() / plan.omega
                beyond = distance_outside(capture, plan.reach_polygon(obs.time))
                trace.capture_outside.append(beyond)
                reason = fall.reason(outside, beyond, pushed)
                if reason:
                    recorder.event(obs.time, f"fall: {reason}", "error")
                    break
            status = "fell" if reason else "done"
        finally:
            _write_json(directory / "status.json", {"status": status})
    metrics = trial_metrics(trace, fell=reason is not None, fall_reason=reason)
    metrics.update(_scenario_metrics(exp, plan, trace, reason is not None))
    _write_json(directory / "metrics.json", metrics)
    return TrialResult(directory, metrics)


def _append(trace: TrialTrace, tel, obs, now, outside: float, com: np.ndarray, model,
            estimated_truth: np.ndarray) -> None:
    trace.time.append(obs.time)
    trace.true_zmp.append(obs.true_zmp)
    trace.zmp_reference.append(now.zmp[0])
    trace.zmp_outside.append(outside)
    trace.solve_ms.append(1e3 * float(tel.solve_time_s.sum()))
    trace.slack.append(float(tel.slack.max()))
    truth = np.concatenate([obs.true_positions.T, obs.true_zmp[:, None]], axis=1)
    trace.measurement_error.append(obs.measured - truth)
    trace.com.append(com)
    if model.leg_indices is None:  # the LIPM's one mass is the hip (torso)
        physical = [1]
    else:  # model order (stance, torso, swing) to plant order (left, torso, right)
        physical = [0, 1, 2] if tel.stance_side == 0 else [2, 1, 0]
    trace.estimate_error.append(tel.estimated_masses - estimated_truth[physical])


def _control_message(tel) -> dict:
    return {name: getattr(tel, name) for name in tel.__dataclass_fields__}


def _scenario_metrics(exp: Experiment, plan: GaitPlan, trace: TrialTrace, fell: bool) -> dict:
    s = exp.scenario
    if not isinstance(s, PathScenario):
        return {}
    grid = occupancy_grid(s)
    g = exp.gait
    inside = sum(grid.footprint_overlaps(f.position, f.yaw, g.foot_length_m, g.foot_width_m)
                 for f in plan.footsteps)
    final = np.asarray(trace.com[-1]) if trace.com else np.full(2, np.inf)
    reached = (not fell) and float(np.linalg.norm(final - np.asarray(s.goal))) <= s.goal_tolerance_m
    return {"reached_goal": bool(reached), "footsteps_in_obstacles": int(inside),
            "n_footsteps": len(plan.footsteps)}


def run_directory(exp: Experiment, root: Path) -> Path:
    """A new, unique run directory ``root/<name>/<UTC time>-<model>``."""
    stamp = dt.datetime.now(dt.UTC).strftime("%Y%m%dT%H%M%S")
    base = Path(root) / exp.name / f"{stamp}-{exp.model}"
    directory, k = base, 1
    while directory.exists():
        directory, k = base.with_name(f"{base.name}-{k}"), k + 1
    directory.mkdir(parents=True)
    return directory


def run_experiment(
    exp: Experiment, toml_text: str, root: Path, progress: Callable[[str], None] = lambda _: None
) -> Path:
    """Run every trial of an experiment and write its run directory; returns it."""
    directory = run_directory(exp, root)
    (directory / "experiment.toml").write_text(toml_text)
    (directory / "resolved.json").write_text(exp.model_dump_json(indent=2) + "\n")
    trials = directory / "trials"
    if isinstance(exp.scenario, PushSearchScenario):
        metrics = _push_search(exp, trials, progress)
    else:
        progress(f"{exp.name}: one trial")
        metrics = run_trial(exp, trials / "nominal").metrics
    metrics = {"experiment": exp.name, "model": exp.model, **metrics}
    _write_json(directory / "metrics.json", metrics)
    return directory


def _push_search(exp: Experiment, trials: Path, progress: Callable[[str], None]) -> dict:
    s = exp.scenario
    axis = {"x": 0, "y": 1}[s.push_direction]
    end = s.push_start_s + s.push_duration_s + s.recovery_s

    def survives(force: float) -> bool:
        vector = [0.0, 0.0]
        vector[axis] = force
        name = f"push_{force:+09.2f}N".replace(".", "p")
        progress(f"{exp.name}: push {force:+.1f} N")
        push = Push(s.push_start_s, s.push_duration_s, tuple(vector))
        result = run_trial(exp, trials / name, (push,), end_s=end)
        return not result.metrics["fell"]

    nominal = run_trial(exp, trials / "nominal", end_s=end).metrics
    if nominal["fell"]:
        return {**nominal, "max_force_positive_n": None, "max_force_negative_n": None,
                "note": "the unpushed walk already falls; no push limit"}
    positive = bisect_limit(survives, 0.0, s.max_force_n, s.resolution_n)
    negative = bisect_limit(lambda f: survives(-f), 0.0, s.max_force_n, s.resolution_n)
    return {
        **nominal,
        "max_force_positive_n": positive.limit,
        "max_force_negative_n": -negative.limit,
        "force_resolution_n": s.resolution_n,
        "force_search_capped": positive.capped or negative.capped,
        "force_probes_n": [f for f, _ in positive.probes] + [-f for f, _ in negative.probes],
        "paper_max_force_positive_n": PAPER_PUSH_LIMITS_N["positive"],
        "paper_max_force_negative_n": PAPER_PUSH_LIMITS_N["negative"],
    }
