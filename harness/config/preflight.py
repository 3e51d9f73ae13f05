"""Checks before any work that the schema alone cannot make: that the planner can
plan every trial (a path scenario's start and goal free and joined, a push phase
that the plan reaches), and that the work stays within the limits below.

``config.load_experiment`` runs them on every trial an experiment can pose (each
sweep point, both ends of each search), so ``tmh run`` and ``tmh validate`` stop
with exit 2 and nothing written. Each error names the file, the dotted key, the
value and the limit or the reason.
"""

import math
from typing import Any

from harness.config.scenarios import LAP_FRACTION, footsteps, occupancy_grid
from harness.config.schema import (
    ConfigError,
    DiskScenario,
    Experiment,
    OmniScenario,
    PathScenario,
    WalkScenario,
)
from harness.config.search import max_probes
from walking.exceptions import NoPathFound, WalkingError
from walking.planning.gait import GaitPlan
from walking.robot.kinematics import kinematics
from walking.state_machine import PhaseTimings

#: A path scenario's grid map, in cells (A* and the obstacles' growth run in Python).
MAX_GRID_CELLS = 250_000
#: Terrain tiles (each a MuJoCo box, and a cube in the log's scene).
MAX_TILES = 10_000
#: One trial's simulated time [s] (COMAN runs at about 6x real time on one core).
MAX_SIMULATED_S = 600.0
#: One trial's physics steps (its simulated time over ``plant.physics_dt_s``).
MAX_PHYSICS_STEPS = 1_000_000
#: One trial's control cycles (MPC solves: its simulated time over ``controller.control_dt_s``).
MAX_CONTROL_CYCLES = 60_000
#: Trials one experiment may pose (models x sweep points x each search's most probes).
MAX_TRIALS = 10_000


def problem(source: str, key: str, message: str, value: Any) -> ConfigError:
    """A ConfigError laid out like the schema's: file, dotted key, message, value."""
    return ConfigError(f"{source}: invalid experiment configuration\n"
                       f"  {key}: {message} (got {value!r})")


def check_trial_count(exp: Experiment, n_points: int, source: str) -> None:
    """Refuse an experiment that can pose more than :data:`MAX_TRIALS` trials."""
    per_point = sum(max_probes(s.low, s.high, s.resolution) for s in exp.search) or 1
    total = len(exp.compare or [exp.model]) * n_points * per_point
    if total > MAX_TRIALS:
        key = "sweep" if n_points > 1 else "search"
        raise problem(source, key, f"the experiment can pose {total} trials "
                      f"({n_points} sweep points); the limit is {MAX_TRIALS} (MAX_TRIALS in "
                      "harness/config/preflight.py): split it into several runs", n_points)


def check_trial(trial: Experiment, source: str) -> None:
    """Everything about one trial that can fail before it runs, as a ConfigError."""
    s = trial.scenario
    if isinstance(s, PathScenario):
        _check_path(trial, s, source)
    terrain = getattr(s, "terrain", None)
    if terrain is not None:
        tiles = round(terrain.size_m / terrain.tile_m) ** 2
        if tiles > MAX_TILES:
            side = terrain.size_m / math.isqrt(MAX_TILES)
            raise problem(source, "scenario.terrain.tile_m",
                          f"{tiles} tiles on the {terrain.size_m:g} m square; the limit is "
                          f"{MAX_TILES} (MAX_TILES): tiles of at least {side:.3g} m",
                          terrain.tile_m)
    if trial.plant.kind == "humanoid":
        _check_sole(trial, source)
    _check_rough_duration(trial, source)
    try:
        steps = footsteps(trial)
    except NoPathFound as error:  # the path checks above find the usual causes first
        raise problem(source, "scenario.goal", f"no path: {error}", list(s.goal)) from None
    except WalkingError as error:
        raise problem(source, "scenario", f"the planner refuses it: {error}", s.kind) from None
    _check_duration(trial, steps, source)


def _check_path(trial: Experiment, s: PathScenario, source: str) -> None:
    """The grid's size, then start and goal on the grid, free, and joined."""
    x_min, y_min, x_max, y_max = s.bounds
    cells = (math.ceil((x_max - x_min) / s.cell_size_m - 1e-9)
             * math.ceil((y_max - y_min) / s.cell_size_m - 1e-9))
    if cells > MAX_GRID_CELLS:
        smallest = math.sqrt((x_max - x_min) * (y_max - y_min) / MAX_GRID_CELLS)
        raise problem(source, "scenario.cell_size_m",
                      f"the grid map would have {cells} cells; the limit is {MAX_GRID_CELLS} "
                      f"(MAX_GRID_CELLS): cells of at least {smallest:.3g} m on these bounds",
                      s.cell_size_m)
    clearance = (s.clearance_m if s.clearance_m is not None
                 else trial.gait.half_width_m + trial.gait.foot_width_m)
    grid = occupancy_grid(s).dilated(clearance)
    for name, point in (("start", s.start), ("goal", s.goal)):
        if not grid.contains(point):
            raise problem(source, f"scenario.{name}", "outside the grid map's bounds "
                          f"{list(grid.bounds)} (scenario.bounds)", list(point))
        if not grid.is_free(*grid.cell_of(point)):
            raise problem(source, f"scenario.{name}", "inside an obstacle (inflated by "
                          f"scenario.inflation = {s.inflation:g}, grown by the feet's "
                          f"clearance {clearance:g} m)", list(point))


def _check_sole(trial: Experiment, source: str) -> None:
    """The plan's sole must fit the robot's (the ZMP bounds are drawn on it)."""
    robot = trial.robot.build()
    half = kinematics(robot).legs[0].sole_half
    length, width = float(2 * half[0]), float(2 * half[1])
    for key, value, limit in (("gait.foot_length_m", trial.gait.foot_length_m, length),
                              ("gait.foot_width_m", trial.gait.foot_width_m, width)):
        if value > limit + 1e-9:
            raise problem(source, key, f"larger than the robot's sole ({robot.name}: "
                          f"{length:.3f} x {width:.3f} m)", value)


def _check_rough_duration(trial: Experiment, source: str) -> None:
    """Refuse a schedule or a lap far too long before planning it (planning a
    million steps takes minutes): at least this long, from the scenario alone."""
    s, g = trial.scenario, trial.gait
    if isinstance(s, OmniScenario):
        walking = s.duration_s()
    elif isinstance(s, DiskScenario):  # a lap of the kept circle, in whole steps
        walking = (2 * math.pi * s.keep_distance_m * LAP_FRACTION / s.step_length_m
                   * (g.single_support_s + g.double_support_s))
    else:
        return
    if g.start_s + walking > MAX_SIMULATED_S:
        raise problem(source, _length_key(trial), f"one trial would take at least "
                      f"{g.start_s + walking:.6g} simulated seconds; the limit is "
                      f"{MAX_SIMULATED_S:g} (MAX_SIMULATED_S in harness/config/preflight.py)",
                      _value(trial.model_dump(), _length_key(trial)))


def _check_duration(trial: Experiment, steps: list, source: str) -> None:
    """The trial's simulated time, physics steps and control cycles within the limits."""
    from harness.config.schedule import trial_end  # the trial's own end rule

    g = trial.gait
    plan = GaitPlan(steps, PhaseTimings(g.initialize_s, g.single_support_s, g.double_support_s),
                    g.foot_geometry(),
                    com_height=1.0, t_start=g.start_s)  # the phases' times do not depend on it
    try:
        end = trial_end(trial, plan)
    except ValueError as error:  # a push phase the plan never reaches
        raise problem(source, "scenario.push.phase", str(error), trial.scenario.push.phase
                      ) from None
    limits = ((end, MAX_SIMULATED_S, "simulated seconds", "MAX_SIMULATED_S", _length_key(trial)),
              (end / trial.plant.physics_dt_s, MAX_PHYSICS_STEPS, "physics steps",
               "MAX_PHYSICS_STEPS", "plant.physics_dt_s"),
              (end / trial.controller.control_dt_s, MAX_CONTROL_CYCLES, "control cycles",
               "MAX_CONTROL_CYCLES", "controller.control_dt_s"))
    for amount, limit, what, name, key in limits:
        if amount > limit * (1 + 1e-9):
            detail = f"{len(steps) - 2} steps" + (
                "" if what == "simulated seconds" else f", {end:.6g} s simulated")
            raise problem(source, key, f"one trial would take {amount:.6g} {what} ({detail}); "
                          f"the limit is {limit:g} ({name} in harness/config/preflight.py)",
                          _value(trial.model_dump(), key))


def _length_key(trial: Experiment) -> str:
    """The key that sets how long a trial lasts."""
    s = trial.scenario
    if isinstance(s, WalkScenario):
        push = s.push
        return ("scenario.push.recovery_s" if push is not None and push.recovery_s is not None
                else "scenario.n_steps")
    return {"path": "scenario.goal", "disk": "scenario.keep_distance_m",
            "omni": "scenario.end_s"}[s.kind]


def _value(data: dict, key: str) -> Any:
    for part in key.split("."):
        data = data[part]
    return list(data) if isinstance(data, tuple) else data
