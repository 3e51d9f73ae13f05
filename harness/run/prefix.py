"""A trial's past shared with the trials that differ from it only afterwards.

A push search runs the same walk again and again, each probe with another force
(``push_phases.toml``: 536 probes, 18 different walks): everything before the push
is the same, bit for bit, whatever the push's force or direction. The first such
trial in a worker process keeps a copy of itself a control period before its push
starts (:class:`Prefix`: the rig with its robot, framework, stabilizers and trace,
the last observation, and every record its log has written); a later trial with
the same key starts from a copy of that instead of walking there again, with its
own push scheduled and its own ``trial.json`` in its log. The results are the
ones the trial would have had from the start (``tests/harness/run/test_prefix.py``
checks metrics and logs).

Only humanoid trials with one push (``scenario.push``) share a past; a
:class:`~harness.run.timing.CycleClock` (``tmh bench``) turns it off, so a bench
times whole trials. Copies are kept per process, the most recent
:data:`KEPT` of them.
"""

import copy
import hashlib
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from harness.config.schedule import push_start
from harness.config.schema import Experiment
from harness.log.control_log import ControlLog
from harness.log.humanoid_log import HumanoidLog
from walking.planning.gait import GaitPlan
from walking.sim.model_plant import Push

#: Pasts kept per worker process (push_phases.toml has 18 per model set).
KEPT = 24


def prefix_key(exp: Experiment) -> str | None:
    """What a trial's past depends on: its config with the push's force and
    direction left out; None for a trial that shares its past with none."""
    push = getattr(exp.scenario, "push", None)
    if exp.plant.kind != "humanoid" or push is None:
        return None
    neutral = exp.model_copy(update={"scenario": exp.scenario.model_copy(
        update={"push": push.model_copy(update={"force_n": 0.0, "direction": "x"})})})
    return hashlib.sha256(neutral.model_dump_json().encode()).hexdigest()


def snapshot_time(exp: Experiment, plan: GaitPlan) -> float:
    """The control instant a period before the one in which the push starts [s]."""
    dt = exp.controller.control_dt_s
    start = push_start(exp.scenario.push, plan)
    return max(0.0, (int(start / dt + 1e-9) - 1) * dt)


@dataclass
class Prefix:
    """A trial kept at :func:`snapshot_time`: the rig, the observation it is at,
    its log's state (without its file), the records the log wrote, and its plan
    as built (which places a later trial's pushes: the rig's own plan has been
    replanned since)."""

    rig: Any
    obs: Any
    log: ControlLog
    tape: list[tuple]
    plan: GaitPlan

    @staticmethod
    def plan_as_built(rig: Any) -> GaitPlan:
        """A copy of a rig's plan before its trial runs (the ``plan`` of
        :meth:`take`)."""
        return copy.deepcopy(rig.plan)

    @classmethod
    def take(cls, rig: Any, obs: Any, log: ControlLog, plan: GaitPlan) -> "Prefix":
        """A copy of the trial as it is (its log's records stop being kept), with
        its plan as built (:meth:`plan_as_built`)."""
        tape = log.tape()
        no_file = {id(log._recorder): None}  # the file stays with the trial
        return cls(*_copied(rig, obs, log, no_file), tape, plan)

    @staticmethod
    def open_log(exp: Experiment, path: Path) -> HumanoidLog:
        """Trial ``exp``'s log file, which :meth:`resume` hands to the kept log."""
        return HumanoidLog(exp, path)

    def resume(self, exp: Experiment, log: ControlLog, trial_pushes: tuple[Push, ...]
               ) -> tuple[Any, Any, ControlLog]:
        """A copy of the kept trial as trial ``exp``: its pushes, writing into
        ``log``'s file; the rig, its observation and the log to go on with."""
        rig, obs, kept_log = _copied(self.rig, self.obs, self.log)
        kept_log.take_over(log, self.tape, {
            "trial.json": exp.model_dump_json(indent=2).encode()})
        rig.resume(exp, trial_pushes, kept_log, float(obs.time))
        return rig, obs, kept_log


def _copied(rig: Any, obs: Any, log: ControlLog, memo: dict | None = None) -> tuple:
    """Deep copies of a rig, its observation and its log, sharing what is immutable
    or cannot be copied (the robot description and its kinematics, the MuJoCo spec)."""
    memo = dict(memo or {})
    for shared in (rig.setup.description, rig.setup.kinematics, rig.setup.spec):
        memo[id(shared)] = shared
    return copy.deepcopy((rig, obs, log), memo)


_kept: OrderedDict[str, Prefix] = OrderedDict()


def kept(key: str | None) -> Prefix | None:
    """The past kept for ``key`` in this process, if any."""
    if key is None or key not in _kept:
        return None
    _kept.move_to_end(key)
    return _kept[key]


def keep(key: str, prefix: Prefix) -> None:
    """Keep a past for later trials (the oldest dropped past :data:`KEPT`)."""
    _kept[key] = prefix
    while len(_kept) > KEPT:
        _kept.popitem(last=False)
