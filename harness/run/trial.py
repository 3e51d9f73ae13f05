"""One trial: the control loop, the same for every backend.

A trial is an :class:`~harness.config.schema.Experiment` with one model and no
search or sweep. :func:`run_trial` builds the backend's rig from the config
(:class:`~harness.run.plant.PlantRig` for the model plant,
:class:`~harness.run.humanoid.HumanoidRig` for the MuJoCo humanoid) and runs, every
control period until the trial's end (:func:`~harness.config.schedule.trial_end`):

1. ``rig.control(obs)``: sense, run the walking framework, make the command;
   an MPC that fails is a fall;
2. ``rig.step(command)``: the backend holds it for one control period;
3. the pushes the simulation passed are logged;
4. ``rig.judge(obs)``: record the cycle and say whether the robot fell.

It writes ``log.mcap``, ``metrics.json`` and ``status.json`` into the trial's
directory; ``status.json`` says ``running`` while it runs, then ``done``, or
``interrupted`` / ``error`` if something stopped it (:mod:`harness.run.status`).
A stop asked from outside (:data:`stop_request`, set by a worker's SIGTERM) ends
the loop at the next cycle's end, never inside a write, so the log keeps its footer.
The metrics are the same on both backends (:func:`~harness.run.metrics.trial_metrics`,
the scenario's, the pushes'), plus each rig's own.

A humanoid push trial whose walk up to its push a trial in this process already
walked starts from that trial's kept past (:mod:`harness.run.prefix`), with the
same results.
"""

import signal
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from harness.config.scenarios import scenario_metrics
from harness.config.schedule import pushes, trial_end
from harness.config.schema import Experiment
from harness.log.control_log import ControlLog
from harness.run.humanoid import HumanoidRig
from harness.run.metrics import TrialTrace, trial_metrics
from harness.run.plant import PlantRig
from harness.run.prefix import Prefix, keep, kept, prefix_key, snapshot_time
from harness.run.pushes import PushEvents, push_metrics, ramp_metrics
from harness.run.status import stopped_status, write_json, write_status
from harness.run.timing import NO_CLOCK, CycleClock
from walking.exceptions import SolverError
from walking.planning.gait import GaitPlan
from walking.sim.backend import Backend
from walking.sim.model_plant import Push

#: The loop's own part of a cycle: push events, the fall check, the loop itself.
LOOP = "loop, events, fall check"


@dataclass(frozen=True)
class TrialResult:
    """What a trial leaves behind: its directory and its metrics."""

    directory: Path
    metrics: dict


class Rig(Protocol):
    """A backend with the glue between it and the walking framework, built from a config.

    Attributes:
        plan: The gait plan (the disk's steering may replan it as the trial runs).
        backend: The simulator (:class:`~walking.sim.backend.Backend`).
        trace: The signals the shared metrics are computed from.
        total_mass_kg: The robot's mass [kg] (push-ramp metrics).
    """

    plan: GaitPlan
    backend: Backend
    trace: TrialTrace
    total_mass_kg: float

    def open_log(self, path: Path) -> ControlLog:
        """The trial's MCAP log (a context manager; nothing written when disabled)."""

    def reset(self, trial_pushes: tuple[Push, ...], log: ControlLog) -> Any:
        """Build the backend and the framework, schedule the pushes, log the setup;
        return the first observation."""

    def control(self, obs: Any) -> Any:
        """One control cycle's command from an observation.

        Raises:
            SolverError: The MPC failed (the trial counts it as a fall).
        """

    def step(self, command: Any) -> Any:
        """Hold the command for one control period; the observation at its end."""

    def judge(self, obs: Any) -> str | None:
        """Record the cycle that ``obs`` ends; why the robot fell, or None."""

    def path(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The COM's ground track (N, 2) and the soles' corners (N, 2, 4, 2) or None,
        world frame [m], for the scenario's success."""

    def metrics(self, obs: Any, fell_at: float | None) -> dict:
        """The rig's own metrics at the trial's end (``fell_at``: when it fell [s])."""


#: Set to stop the running trial at the next cycle's end (a worker's SIGTERM handler,
#: :mod:`harness.run.store`): it ends as if SIGTERM had raised SystemExit there.
stop_request = threading.Event()
#: Set while the trial loop runs (where :data:`stop_request` is checked every cycle).
looping = threading.Event()


def make_rig(exp: Experiment, clock: CycleClock | None = None) -> Rig:
    """The rig of the experiment's plant (timing its parts on ``clock``, if given)."""
    clock = clock or NO_CLOCK
    return HumanoidRig(exp, clock) if exp.plant.kind == "humanoid" else PlantRig(exp, clock)


def run_trial(exp: Experiment, directory: Path, *,
              on_cycle: Callable[[Backend], bool] | None = None,
              clock: CycleClock | None = None) -> TrialResult:
    """Simulate one trial, record it and measure it.

    Args:
        exp: The trial's configuration.
        directory: Trial directory to create (log.mcap, metrics.json, status.json).
        on_cycle: Called with the backend after every control period (a viewer);
            returning False stops the trial early (recorded as such).
        clock: Times the loop's parts (``tmh bench``); nothing is timed without it.
    """
    directory.mkdir(parents=True, exist_ok=True)
    write_status(directory, "running")
    key = prefix_key(exp) if clock is None else None  # a bench times whole trials
    past = kept(key)
    # a trial that resumes a kept past goes on with a copy of its rig: none is built
    rig = make_rig(exp, clock) if past is None else None
    clock = clock or NO_CLOCK
    plan = rig.plan if past is None else past.plan
    trial_pushes = pushes(exp, plan)
    push_events = PushEvents(trial_pushes)
    reason, fell_at, stopped = None, None, False
    path = directory / "log.mcap"
    with rig.open_log(path) if past is None else past.open_log(exp, path) as log:
        take_at = built = None
        if past is not None:  # a kept trial's past, this trial's push and log
            rig, obs, log = past.resume(exp, log, trial_pushes)
            plan = rig.plan
        else:
            if key is not None:
                log.start_tape()
                take_at = snapshot_time(exp, plan)
                built = Prefix.plan_as_built(rig)
            obs = rig.reset(trial_pushes, log)
        clock.restart()
        looping.set()
        try:
            while obs.time < trial_end(exp, plan) - 1e-9:
                if take_at is not None and obs.time >= take_at - 1e-9:
                    take_at = None
                    try:  # an optimisation: a past that cannot be kept fails no trial
                        keep(key, Prefix.take(rig, obs, log, built))
                    except Exception as error:
                        log.event(obs.time, f"past not kept for later trials: {error!r}",
                                  "warning")
                try:
                    command = rig.control(obs)
                except SolverError as error:  # the controller gave up: that is a fall
                    reason, fell_at = f"MPC failed: {error}", obs.time
                    log.event(obs.time, f"fall: {reason}", "error")
                    break
                obs = rig.step(command)
                for time_s, text in push_events.due(obs.time):
                    log.event(time_s, text)
                reason = rig.judge(obs)
                clock.mark(LOOP)
                clock.cycle()
                if stop_request.is_set():  # a safe point: no write is half done
                    raise SystemExit(128 + signal.SIGTERM)
                if reason:
                    fell_at = obs.time
                    log.event(obs.time, f"fall: {reason}", "error")
                    break
                if on_cycle is not None and not on_cycle(rig.backend):
                    log.event(obs.time, "stopped by the viewer", "warning")
                    stopped = True
                    break
            if reason is None and not stopped:
                log.event(obs.time, "trial complete")
        except BaseException as error:  # the log is closed by the recorder either way
            write_status(directory, stopped_status(error), error, obs.time)
            raise
        finally:
            looping.clear()
    fell = reason is not None
    com, soles = rig.path()
    metrics = trial_metrics(rig.trace, fell=fell, fall_reason=reason, duration_s=obs.time)
    metrics.update(rig.metrics(obs, fell_at))
    metrics.update(scenario_metrics(exp, plan.footsteps, com, fell, soles))
    metrics.update(ramp_metrics(exp, trial_pushes, obs.time, fell_at, rig.total_mass_kg))
    metrics.update(push_metrics(exp, trial_pushes, plan, obs.time))
    write_json(directory / "metrics.json", metrics)
    write_status(directory, "done")
    return TrialResult(directory, metrics)
