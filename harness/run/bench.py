"""``tmh bench``: what a control cycle costs, measured on this machine.

- ``mpc``: one control cycle's QPs, per model and per solver (below);
- ``humanoid``: the humanoid loop's real-time factors (CPU and wall time) and a
  breakdown of a cycle whose parts add up to it (:mod:`harness.run.timing`);
- ``recording``: the share of a trial's CPU time that recording takes.

``mpc``: a closed-loop walk on the model plant is run once with the reference solver
(DAQP's persistent model) while every QP it poses (estimated state and references
of both planes) is kept. Each solver then re-solves the same QPs; the time of a
cycle is both planes' vector build and solve. The unconstrained closed-form
solution is the floor. Timings are wall-clock on this machine: compare ratios.
"""

import dataclasses
import multiprocessing
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from pathlib import Path
from typing import TextIO

import numpy as np

from harness.config.schedule import trial_end
from harness.config.schema import MODELS, Experiment
from harness.run.controller import build_controller, framework_settings
from harness.run.humanoid_setup import build_setup
from harness.run.plant import gait_plan, plant_binding, plant_model
from harness.run.timing import PHYSICS, RECORDING, VISUALS, CycleClock
from harness.run.trial import run_trial
from walking.control.landing import QUINTIC_STAGE
from walking.control.mpc import PlaneReferences, WalkingMpc
from walking.control.qp import QPSOLVERS_PREFIX, available_solvers
from walking.exceptions import SolverError
from walking.framework import WalkingFramework
from walking.robot.ankle_compliance import FOOT_DAMPING_STAGE
from walking.robot.command import COMMAND_STAGE
from walking.robot.frames import MEASURE_STAGE
from walking.robot.ik import IK_STAGE
from walking.robot.joint_control import MOTION_STAGE
from walking.robot.sensors import IMU_STAGE, ZMP_STAGE
from walking.sim.model_plant import ModelPlant

REFERENCE_SOLVER = "daqp"


def controller_model(exp: Experiment):
    """The experiment's controller model on its model plant, and whether it decides
    landings (``harness.run.controller.build_controller``)."""
    return build_controller(exp.model, plant_binding(exp), exp.plant.free_legs)


def record_qps(exp: Experiment) -> list[tuple[np.ndarray, list[PlaneReferences], list]]:
    """Run the experiment's walk and return every cycle's (states (2, n), references,
    landing decisions)."""
    plan = gait_plan(exp)
    model, decide = controller_model(exp)
    framework = WalkingFramework(model, plan, framework_settings(exp), decide_landing=decide)
    plant = ModelPlant(plant_model(exp), exp.plant.physics_dt_s, exp.plant.noise_std_m,
                       exp.plant.noise_clip_m, (), exp.seed)
    cycles: list[tuple[np.ndarray, list[PlaneReferences], list]] = []
    solve = framework.mpc.solve
    pending: dict[int, tuple] = {}

    def recording_solve(plane, x0, references, landing=None):
        pending[plane] = (np.array(x0), references, landing)
        if plane == 1:
            cycles.append((np.stack([pending[0][0], pending[1][0]]),
                           [pending[0][1], pending[1][1]], [pending[0][2], pending[1][2]]))
        return solve(plane, x0, references, landing)

    framework.mpc.solve = recording_solve
    obs = plant.reset(framework.initial_plant_positions())
    while obs.time < trial_end(exp, plan) - 1e-9:
        jerks, _ = framework.step(obs.time, obs.measured)
        obs = plant.step(jerks.T, exp.controller.control_dt_s)
    return cycles


def _time_cycles(mpc: WalkingMpc, cycles) -> tuple[np.ndarray, np.ndarray]:
    times, inputs = [], []
    for states, references, landings in cycles:
        start = time.perf_counter()
        first = [mpc.solve(p, states[p], references[p], landings[p]).first_input
                 for p in (0, 1)]
        times.append(time.perf_counter() - start)
        inputs.append(np.stack(first))
    return 1e3 * np.array(times), np.array(inputs)


def _time_unconstrained(mpc: WalkingMpc, cycles) -> np.ndarray:
    times = []
    for states, references, _ in cycles:
        start = time.perf_counter()
        for p in (0, 1):
            mpc.unconstrained(states[p], references[p])
        times.append(time.perf_counter() - start)
    return 1e3 * np.array(times)


def _mpc(model, settings, solver: str) -> WalkingMpc:
    """The walk's MPC with another solver."""
    return WalkingMpc(model, settings.control_dt, dataclasses.replace(settings.mpc, solver=solver))


def _replay(model, settings, solver: str, cycles) -> tuple[np.ndarray, np.ndarray]:
    return _time_cycles(_mpc(model, settings, solver), cycles)


def _replay_in_subprocess(model, settings, solver: str, cycles, timeout_s: float):
    """Replay in a fresh process, so that a solver that hangs costs ``timeout_s`` at most."""
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        future = pool.submit(_replay, model, settings, solver, cycles)
        try:
            return future.result(timeout=timeout_s)
        except FuturesTimeout:
            for process in list(pool._processes.values()):  # stop the stuck solve
                process.kill()
            raise TimeoutError(f"{solver} did not finish the walk in {timeout_s:.0f} s") from None


def bench_mpc(
    exp: Experiment, solvers: list[str] | None, out: TextIO, timeout_s: float = 120.0
) -> list[dict]:
    """Print and return a table: model, solver, median and p99 ms per cycle, agreement."""
    names = solvers or [REFERENCE_SOLVER, QPSOLVERS_PREFIX + "daqp"] + [
        s for s in available_solvers() if s != "daqp"]
    rows = []
    out.write(f"MPC cost per control cycle (both planes, build + solve), "
              f"T_s = {exp.controller.control_dt_s * 1e3:.0f} ms, walk: {exp.name}\n")
    out.write(f"{'model':<11} {'solver':<16} {'median ms':>10} {'p99 ms':>9} "
              f"{'x floor':>8} {'max |du| vs daqp':>17}\n")
    for model_name in MODELS:
        model_exp = exp.model_copy(update={"model": model_name})
        cycles = record_qps(model_exp)
        model, _ = controller_model(model_exp)
        base = framework_settings(model_exp)

        reference_mpc = _mpc(model, base, REFERENCE_SOLVER)
        floor = _time_unconstrained(reference_mpc, cycles)
        floor_ms = float(np.median(floor))
        _, reference = _time_cycles(reference_mpc, cycles)
        scale = max(float(np.abs(reference).max()), 1e-9)
        row = dict(model=model_name, solver="unconstrained (floor)", median_ms=floor_ms,
                   p99_ms=float(np.percentile(floor, 99)), agreement=None)
        for solver in [None, *names]:
            if solver is not None:
                try:
                    times, inputs = _replay_in_subprocess(model, base, solver, cycles,
                                                          timeout_s)
                    row = dict(model=model_name, solver=solver,
                               median_ms=float(np.median(times)),
                               p99_ms=float(np.percentile(times, 99)),
                               agreement=float(np.abs(inputs - reference).max() / scale))
                except (SolverError, TimeoutError) as error:
                    row = dict(model=model_name, solver=solver, median_ms=None,
                               p99_ms=None, agreement=f"failed: {error}")
            rows.append(row)
            _write_row(out, row, floor_ms)
            out.flush()
        out.write(f"  ({len(cycles)} cycles; agreement: largest jerk difference over "
                  f"the walk relative to the largest jerk)\n")
    return rows


#: The parts of a cycle that recording takes (:mod:`harness.run.timing`).
RECORDING_PARTS = (RECORDING, VISUALS)


def _write_row(out: TextIO, row: dict, floor_ms: float) -> None:
    if row["median_ms"] is None:
        out.write(f"{row['model']:<11} {row['solver']:<16} {row['agreement']}\n")
        return
    agreement = "" if row["agreement"] is None else f"{row['agreement']:.1e}"
    out.write(f"{row['model']:<11} {row['solver']:<16} {row['median_ms']:>10.3f} "
              f"{row['p99_ms']:>9.3f} {row['median_ms'] / floor_ms:>8.1f} {agreement:>17}\n")


def _timed_trial(exp: Experiment, directory: Path) -> tuple[dict, CycleClock, float, float]:
    """Run a trial with a clock; its metrics, the clock, and the whole trial's CPU
    and wall time [s] (setup and metrics included)."""
    clock = CycleClock()
    cpu, wall = time.process_time(), time.perf_counter()
    metrics = run_trial(exp, directory, clock=clock).metrics
    return metrics, clock, time.process_time() - cpu, time.perf_counter() - wall


def bench_recording(exp: Experiment, out: TextIO, repeats: int = 5) -> dict:
    """CPU time of one trial with recording off and on, ``repeats`` pairs run back to
    back; prints the recording share, the median of the pairs' shares, and the
    share the control loop's clock gives.

    A share from each pair (its two runs seconds apart) is steadier than one from
    each arm's median: a shared host's speed moves by tens of percent within an
    hour, and both runs of a pair see the same speed. The pairs alternate their
    order (off first, then on first), so a host speeding up or slowing down favours
    neither arm, and an untimed trial first pays what a process pays once (the
    compiled stages' check, the code's fingerprint), which a sweep's worker pays
    once for all its trials. Steadier still is the loop's own split
    (:class:`CycleClock`, the parts ``tmh bench humanoid`` prints) of the runs
    with recording on, cycle by cycle; it leaves out what recording costs outside
    the loop (opening the log, the static scene, the footer).
    """
    def recording(enabled: bool) -> Experiment:
        return exp.model_copy(update={"recording": exp.recording.model_copy(
            update={"enabled": enabled})})

    pairs: list[tuple[float, float]] = []
    loop: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        _timed_trial(recording(True), Path(tmp) / "warm-up")
        for k in range(repeats):
            runs = {enabled: _timed_trial(recording(enabled), Path(tmp) / f"{enabled}-{k}")
                    for enabled in ((False, True) if k % 2 == 0 else (True, False))}
            (_, _, off, _), (_, clock, on, _) = runs[False], runs[True]
            pairs.append((off, on))
            recorded = sum(clock.cpu[part] for part in RECORDING_PARTS)
            loop.append(recorded / max(sum(clock.cpu.values()), 1e-12))
    shares = [(on - off) / on for off, on in pairs]
    share = float(np.median(shares))
    off, on = (float(np.median(arm)) for arm in zip(*pairs, strict=True))
    out.write(f"trial {exp.name} ({exp.model}), {repeats} pairs, CPU time (medians): "
              f"recording off {off:.3f} s, on {on:.3f} s; recording is {100 * share:.1f} % "
              f"of the trial (median of the pairs; they range "
              f"{100 * min(shares):.1f}-{100 * max(shares):.1f} %), "
              f"{100 * float(np.median(loop)):.1f} % of the control loop by its clock "
              f"(range {100 * min(loop):.1f}-{100 * max(loop):.1f} %)\n")
    return {"cpu_off_s": off, "cpu_on_s": on, "recording_share": share,
            "recording_shares": shares, "loop_recording_share": float(np.median(loop)),
            "loop_recording_shares": loop}


def bench_humanoid(exp: Experiment, out: TextIO, seconds: float = 10.0) -> dict:
    """Real-time factors of a humanoid trial, recording on, and where a cycle's time goes.

    One trial of about ``seconds`` simulated runs with a :class:`CycleClock`: the
    loop's CPU time (one core) and wall time give the real-time factors, and the
    parts the trial loop and the rig mark give the breakdown, which adds up to the
    loop's total. The whole trial's factors (building the robot and the metrics
    included) are given too. The MPC's median and 99th percentile per cycle (both
    planes, vectors and solve) come from the trial's metrics.

    The host's speed moves by up to a factor of two from hour to hour, and the
    physics moves with it; so the cycle is also given in units of its own physics
    (``cycle_over_physics``, steadier than the host), beside the physics alone's
    real-time factor (``physics_realtime_factor``, the ceiling) and the ratio a
    target real-time factor needs on this host (``cycle_over_physics_for`` 25x and
    30x: the physics' factor over the target).
    """
    if exp.plant.kind != "humanoid":
        raise ValueError(f"{exp.name} does not run on the humanoid (plant.kind = 'humanoid')")
    short = exp.model_copy(update={"scenario": exp.scenario.model_copy(
        update={"n_steps": max(1, int(seconds / exp.gait.single_support_s / 1.5))})})
    # loading the compiled stages and checking them against numpy is once per
    # process (each worker of a sweep), not part of a trial's time
    setup = build_setup(short)
    kin = setup.kinematics
    paths = {"IK": IK_STAGE.path(kin), "measurement": MEASURE_STAGE.path(kin, setup.mass_map),
             "IMU attitude": IMU_STAGE.path(kin), "F/T ZMP": ZMP_STAGE.path(),
             "planned motion": MOTION_STAGE.path(), "foot damping": FOOT_DAMPING_STAGE.path(),
             "landing quintic": QUINTIC_STAGE.path(),
             "command": COMMAND_STAGE.path(setup.mass_map)}
    with tempfile.TemporaryDirectory() as tmp:
        metrics, clock, trial_cpu, trial_wall = _timed_trial(short, Path(tmp) / "trial")
    simulated, n = metrics["simulated_s"], max(clock.cycles, 1)
    loop_cpu, loop_wall = sum(clock.cpu.values()), sum(clock.wall.values())
    parts = sorted(clock.cpu, key=lambda k: -clock.cpu[k])
    result = {
        "experiment": exp.name, "model": exp.model, "simulated_s": simulated,
        "cycles": clock.cycles, "recording": exp.recording.enabled,
        "compiled_stages": paths,
        "realtime_factor_cpu": simulated / loop_cpu,
        "realtime_factor_wall": simulated / loop_wall,
        "trial_realtime_factor_cpu": simulated / trial_cpu,
        "trial_realtime_factor_wall": simulated / trial_wall,
        "cycle_us_cpu": 1e6 * loop_cpu / n, "cycle_us_wall": 1e6 * loop_wall / n,
        "breakdown_us_per_cycle": {k: 1e6 * clock.cpu[k] / n for k in parts},
        "breakdown_wall_us_per_cycle": {k: 1e6 * clock.wall[k] / n for k in parts},
        "mpc_ms_median": metrics["mpc_solve_ms_median"],
        "mpc_ms_p99": metrics["mpc_solve_ms_p99"],
    }
    physics = clock.cpu.get(PHYSICS, 0.0)
    if physics > 0:
        ceiling = simulated / physics
        result.update({"physics_realtime_factor": ceiling,
                       "cycle_over_physics": loop_cpu / physics,
                       "cycle_over_physics_for": {f"{x}x": ceiling / x for x in (25, 30)}})
    out.write(f"{exp.name} ({exp.model}), {simulated:.1f} s simulated, {clock.cycles} "
              f"cycles, recording {'on' if exp.recording.enabled else 'off'}\n"
              f"  stages: {', '.join(f'{k} {v}' for k, v in paths.items())}\n"
              f"  real-time factor: {result['realtime_factor_cpu']:.1f}x CPU time (one "
              f"core), {result['realtime_factor_wall']:.1f}x wall time; whole trial "
              f"(building the robot, metrics) {result['trial_realtime_factor_cpu']:.1f}x "
              f"CPU, {result['trial_realtime_factor_wall']:.1f}x wall\n"
              f"  MPC per cycle (both planes): median {result['mpc_ms_median']:.3f} ms, "
              f"p99 {result['mpc_ms_p99']:.3f} ms\n"
              f"  a {1e3 * exp.controller.control_dt_s:g} ms cycle, CPU time:\n")
    for k in parts:
        us = result["breakdown_us_per_cycle"][k]
        out.write(f"    {k:<40} {us:8.0f} us  {100 * us / result['cycle_us_cpu']:5.1f} %\n")
    out.write(f"    {'total':<40} {result['cycle_us_cpu']:8.0f} us  100.0 %\n")
    if physics > 0:
        need = result["cycle_over_physics_for"]
        out.write(f"  in units of its physics (steadier than the host): the cycle costs "
                  f"{result['cycle_over_physics']:.2f} times its physics; the physics alone "
                  f"runs at {result['physics_realtime_factor']:.0f}x, so 25x needs "
                  f"{need['25x']:.2f} and 30x {need['30x']:.2f} on this host\n")
    return result
