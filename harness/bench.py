"""``tmh bench mpc``: what one control cycle's QPs cost, per model and per solver.

A closed-loop walk on the model plant is run once with the reference solver
(DAQP's persistent model) while every QP it poses (estimated state and references
of both planes) is kept. Each solver then re-solves the same QPs; the time of a
cycle is both planes' vector build and solve. The unconstrained closed-form
solution is the floor. Timings are wall-clock on this machine: compare ratios.
"""

import time
from typing import TextIO

import numpy as np

from harness.config import Experiment
from harness.runner import controller_model, framework_settings, gait_plan, plant_model
from walking.control.mpc import MpcSettings, PlaneReferences, WalkingMpc
from walking.control.qp import QPSOLVERS_PREFIX, available_solvers
from walking.exceptions import SolverError
from walking.framework import WalkingFramework
from walking.sim.model_plant import ModelPlant

REFERENCE_SOLVER = "daqp"


def record_qps(exp: Experiment) -> list[tuple[np.ndarray, list[PlaneReferences]]]:
    """Run the experiment's walk and return every cycle's (states (2, n), references)."""
    plan = gait_plan(exp)
    framework = WalkingFramework(controller_model(exp), plan, framework_settings(exp))
    plant = ModelPlant(plant_model(exp), exp.plant.physics_dt_s, exp.plant.noise_std_m,
                       exp.plant.noise_clip_m, (), exp.seed)
    cycles: list[tuple[np.ndarray, list[PlaneReferences]]] = []
    solve = framework.mpc.solve
    pending: dict[int, tuple[np.ndarray, PlaneReferences]] = {}

    def recording_solve(plane, x0, references):
        pending[plane] = (np.array(x0), references)
        if plane == 1:
            cycles.append((np.stack([pending[0][0], pending[1][0]]),
                           [pending[0][1], pending[1][1]]))
        return solve(plane, x0, references)

    framework.mpc.solve = recording_solve
    obs = plant.reset(framework.initial_plant_positions())
    while obs.time < plan.end_time + exp.scenario.settle_s - 1e-9:
        jerks, _ = framework.step(obs.time, obs.measured)
        obs = plant.step(jerks.T, exp.controller.control_dt_s)
    return cycles


def _time_cycles(mpc: WalkingMpc, cycles) -> tuple[np.ndarray, np.ndarray]:
    times, inputs = [], []
    for states, references in cycles:
        start = time.perf_counter()
        first = [mpc.solve(p, states[p], references[p]).first_input for p in (0, 1)]
        times.append(time.perf_counter() - start)
        inputs.append(np.stack(first))
    return 1e3 * np.array(times), np.array(inputs)


def _time_unconstrained(mpc: WalkingMpc, cycles) -> np.ndarray:
    times = []
    for states, references in cycles:
        start = time.perf_counter()
        for p in (0, 1):
            mpc.unconstrained(states[p], references[p])
        times.append(time.perf_counter() - start)
    return 1e3 * np.array(times)


def bench_mpc(exp: Experiment, solvers: list[str] | None, out: TextIO) -> list[dict]:
    """Print and return a table: model, solver, median and p99 ms per cycle, agreement."""
    names = solvers or [REFERENCE_SOLVER, QPSOLVERS_PREFIX + "daqp"] + [
        s for s in available_solvers() if s != "daqp"]
    rows = []
    out.write(f"MPC cost per control cycle (both planes, build + solve), "
              f"T_s = {exp.controller.control_dt_s * 1e3:.0f} ms, walk: {exp.name}\n")
    out.write(f"{'model':<11} {'solver':<16} {'median ms':>10} {'p99 ms':>9} "
              f"{'x floor':>8} {'max |du| vs daqp':>17}\n")
    for model_name in ("three_mass", "lipm"):
        model_exp = exp.model_copy(update={"model": model_name})
        cycles = record_qps(model_exp)
        model = controller_model(model_exp)
        base = framework_settings(model_exp)

        def build(solver: str) -> WalkingMpc:
            s = base.mpc
            settings = MpcSettings(s.horizon, s.control_moves, s.weights, s.soft_zmp,
                                   s.slack_weight, s.slack_linear_weight, solver)
            return WalkingMpc(model, base.control_dt, settings)

        reference_mpc = build(REFERENCE_SOLVER)
        floor = _time_unconstrained(reference_mpc, cycles)
        _, reference = _time_cycles(reference_mpc, cycles)
        scale = max(float(np.abs(reference).max()), 1e-9)
        rows.append(dict(model=model_name, solver="unconstrained (floor)",
                         median_ms=float(np.median(floor)),
                         p99_ms=float(np.percentile(floor, 99)), agreement=None))
        for solver in names:
            try:
                times, inputs = _time_cycles(build(solver), cycles)
            except SolverError as error:
                rows.append(dict(model=model_name, solver=solver, median_ms=None,
                                 p99_ms=None, agreement=f"failed: {error}"))
                continue
            rows.append(dict(model=model_name, solver=solver,
                             median_ms=float(np.median(times)),
                             p99_ms=float(np.percentile(times, 99)),
                             agreement=float(np.abs(inputs - reference).max() / scale)))
        for row in rows[-len(names) - 1:]:
            _write_row(out, row, float(np.median(floor)))
        out.write(f"  ({len(cycles)} cycles; agreement: largest jerk difference over "
                  f"the walk relative to the largest jerk)\n")
    return rows


def _write_row(out: TextIO, row: dict, floor_ms: float) -> None:
    if row["median_ms"] is None:
        out.write(f"{row['model']:<11} {row['solver']:<16} {row['agreement']}\n")
        return
    agreement = "" if row["agreement"] is None else f"{row['agreement']:.1e}"
    out.write(f"{row['model']:<11} {row['solver']:<16} {row['median_ms']:>10.3f} "
              f"{row['p99_ms']:>9.3f} {row['median_ms'] / floor_ms:>8.1f} {agreement:>17}\n")
