"""The trial loop (``harness.run.trial.run_trial``) with a fake rig: a unit test of the
loop itself, the same for both backends. A failed MPC is a fall, a judged fall stops
the loop, a viewer can stop it, an exception leaves its status and is raised on, the
pushes and the end are logged, and the metrics are merged in order."""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from harness.config.files import load_experiment
from harness.log.control_log import ControlLog
from harness.log.reader import MissingTopicError, read_log
from harness.log.recorder import LOG_LEVELS
from harness.run import trial as trial_module
from harness.run.metrics import TrialTrace, trial_metrics
from harness.run.plant import gait_plan
from harness.run.status import trial_status
from harness.run.trial import run_trial
from walking.exceptions import SolverError

ROOT = Path(__file__).resolve().parents[3]
DT = 0.02
#: One step of 0.1 m and a short settle: the trial ends at 3.1 s (the plan at 2.9 s).
SHORT = ["scenario.n_steps=1", "scenario.step_length_m=0.1", "scenario.settle_s=0.2"]
PUSH = "scenario.push={start_s = 1.0, duration_s = 0.1, force_n = 30.0, recovery_s = 0.5}"


def experiment(*overrides: str):
    return load_experiment(ROOT / "experiments" / "tracking.toml", [*SHORT, *overrides])[0]


class FakeRig:
    """A rig (``harness.run.trial.Rig``) whose every answer the test chooses."""

    def __init__(self, exp, *, fail_at=None, fall_at=None, raise_at=None, error=None,
                 own=None):
        self.exp, self.plan = exp, gait_plan(exp)
        self.backend = SimpleNamespace(name="fake backend")
        self.trace, self.total_mass_kg = TrialTrace(), 80.0
        self.fail_at, self.fall_at, self.raise_at, self.error = fail_at, fall_at, raise_at, error
        self.own = own if own is not None else {"rig_metric": 1.5}
        self.controls, self.steps, self.pushes = [], [], None

    def open_log(self, path: Path) -> ControlLog:
        return ControlLog(self.exp, path)

    def reset(self, trial_pushes, log):
        self.pushes = trial_pushes
        return SimpleNamespace(time=0.0)

    def control(self, obs):
        self.controls.append(obs.time)
        if self.raise_at is not None and obs.time >= self.raise_at - 1e-9:
            raise self.error
        if self.fail_at is not None and obs.time >= self.fail_at - 1e-9:
            raise SolverError("daqp found no solution for plane 1")
        return obs.time

    def step(self, command):
        self.steps.append(command)
        return SimpleNamespace(time=round(command + DT, 9))

    def judge(self, obs):
        t = self.trace
        t.time.append(obs.time)
        t.zmp.append(np.array([0.01, 0.0]))
        t.zmp_reference.append(np.zeros(2))
        for name, value in (("zmp_outside", 0.0), ("solve_ms", 1.0), ("slack", 0.0),
                            ("capture_outside", 0.0)):
            getattr(t, name).append(value)
        t.measurement_error.append(np.zeros((2, 4)))
        t.estimate_error.append(np.zeros((3, 2)))
        t.com.append(np.zeros(2))
        if self.fall_at is not None and obs.time >= self.fall_at - 1e-9:
            return "waist_low"
        return None

    def path(self):
        return np.asarray(self.trace.com), None

    def metrics(self, obs, fell_at):
        return dict(self.own)


@pytest.fixture
def use_rig(monkeypatch):
    """Make run_trial build the given fake rig."""
    def install(rig):
        monkeypatch.setattr(trial_module, "make_rig", lambda exp, clock=None: rig)
        return rig

    return install


def events(directory: Path):
    return read_log(directory / "log.mcap", "/events", complete=True)


def test_a_trial_runs_to_its_end_and_says_so(tmp_path, use_rig):
    rig = use_rig(FakeRig(experiment()))
    result = run_trial(rig.exp, tmp_path)
    end = rig.plan.end_time + 0.2
    assert len(rig.controls) == len(rig.steps) == round(end / DT)
    assert rig.controls[0] == 0.0 and rig.steps[-1] == pytest.approx(end - DT)
    m = result.metrics
    assert m["fell"] is False and m["fall_reason"] is None
    assert m["duration_s"] == pytest.approx(end) and m["succeeded"] is True
    log = events(tmp_path)
    assert log["message"].tolist() == ["trial complete"]
    assert log["log_time_s"].iloc[-1] == pytest.approx(end)
    assert trial_status(tmp_path) == {"status": "done"}
    assert result.directory == tmp_path


def test_a_failed_mpc_is_a_fall_with_an_error_event(tmp_path, use_rig):
    rig = use_rig(FakeRig(experiment(), fail_at=1.0))
    m = run_trial(rig.exp, tmp_path).metrics
    assert m["fell"] is True and m["succeeded"] is False
    assert m["fall_reason"] == "MPC failed: daqp found no solution for plane 1"
    assert rig.steps[-1] == pytest.approx(1.0 - DT)  # no step after the failed control
    assert m["duration_s"] == pytest.approx(1.0)  # the last judged cycle
    (event,) = events(tmp_path).to_dict("records")
    assert event["message"] == "fall: MPC failed: daqp found no solution for plane 1"
    assert event["level"] == LOG_LEVELS["error"]
    assert event["log_time_s"] == pytest.approx(1.0)
    assert trial_status(tmp_path) == {"status": "done"}  # a fall is a result, not an error


def test_a_judged_fall_stops_the_loop_and_is_the_fall_reason(tmp_path, use_rig):
    rig = use_rig(FakeRig(experiment(), fall_at=0.5))
    m = run_trial(rig.exp, tmp_path).metrics
    assert (m["fell"], m["fall_reason"]) == (True, "waist_low")
    assert rig.controls[-1] == pytest.approx(0.5 - DT)  # the cycle that ended at 0.5 s
    assert events(tmp_path)["message"].tolist() == ["fall: waist_low"]


def test_a_viewer_returning_false_stops_the_trial_with_an_event(tmp_path, use_rig):
    rig = use_rig(FakeRig(experiment()))
    seen = []

    def on_cycle(backend):
        seen.append(backend)
        return len(seen) < 10

    m = run_trial(rig.exp, tmp_path, on_cycle=on_cycle).metrics
    assert len(rig.steps) == 10 and all(b is rig.backend for b in seen)
    assert m["fell"] is False and m["duration_s"] == pytest.approx(10 * DT)
    log = events(tmp_path)
    assert "stopped by the viewer" in log["message"].tolist()
    stop = log[log["message"] == "stopped by the viewer"].iloc[0]
    assert stop["level"] == LOG_LEVELS["warning"] and stop["log_time_s"] == pytest.approx(0.2)
    assert "trial complete" not in log["message"].tolist()  # stopped, not complete

@pytest.mark.parametrize(("error", "status"), [(RuntimeError("IK diverged"), "error"),
                                               (KeyboardInterrupt(), "interrupted")])
def test_an_exception_in_the_loop_leaves_its_status_and_is_raised_on(tmp_path, use_rig,
                                                                     error, status):
    rig = use_rig(FakeRig(experiment(), raise_at=0.4, error=error))
    with pytest.raises(type(error)):
        run_trial(rig.exp, tmp_path)
    record = trial_status(tmp_path)
    assert record["status"] == status
    assert record["error"] == ("RuntimeError: IK diverged" if status == "error"
                               else "KeyboardInterrupt")
    assert record["time_s"] == pytest.approx(0.4)
    assert not (tmp_path / "metrics.json").exists()
    # the log was closed (complete, or read_log would raise DamagedLogError), no end event
    with pytest.raises(MissingTopicError, match="no topic '/events'"):
        events(tmp_path)


def test_pushes_are_handed_to_the_rig_and_logged_as_the_simulation_passes_them(
        tmp_path, use_rig):
    rig = use_rig(FakeRig(experiment(PUSH)))
    m = run_trial(rig.exp, tmp_path).metrics
    (push,) = rig.pushes
    assert (push.start_s, push.duration_s, push.force_n) == (1.0, 0.1, (30.0, 0.0))
    log = events(tmp_path)
    assert log["message"].tolist() == ["push start: 30 N (30, 0) for 0.1 s", "push end",
                                       "trial complete"]
    assert log["log_time_s"].tolist() == pytest.approx([1.0, 1.1, 1.6])  # 1.0 + 0.1 + 0.5
    assert m["push_phase"] == "initialize" and m["push_stance_foot"] == "left"
    assert m["push_timing"][0]["force_n"] == [30.0, 0.0]


def test_the_metrics_are_the_shared_ones_then_the_rigs_then_the_scenarios(tmp_path, use_rig):
    own = {"rig_metric": 1.5, "duration_s": -1.0, "succeeded": "the rig's"}
    rig = use_rig(FakeRig(experiment(), own=own))
    m = run_trial(rig.exp, tmp_path).metrics
    shared = list(trial_metrics(TrialTrace(), False, None))
    assert list(m)[:len(shared)] == shared
    assert list(m)[len(shared):] == ["rig_metric", "succeeded"]
    assert m["duration_s"] == -1.0  # the rig's own metric after the shared ones ...
    assert m["succeeded"] is True  # ... and the scenario's after the rig's
    assert json.loads((tmp_path / "metrics.json").read_text()) == m
