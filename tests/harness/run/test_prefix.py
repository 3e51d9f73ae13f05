"""A push trial started from a kept past is the trial run from the start: same
metrics, same log (its own config attached), on the MuJoCo humanoid."""

import json
from pathlib import Path

import pytest

from harness.config.files import load_experiment
from harness.log.reader import LogReader, read_log
from harness.run import prefix
from harness.run.trial import run_trial

ROOT = Path(__file__).resolve().parents[3]
#: Timings differ between any two runs.
TIMING = {"wall_time_s", "realtime_factor", "mpc_solve_ms_median", "mpc_solve_ms_p99"}


def _push_trial(force: float, direction: str = "x"):
    exp, _ = load_experiment(ROOT / "experiments/push_phases.toml", [
        "sweep={}", "search=[]", 'compare=["three_mass"]', "model=three_mass",
        "scenario.n_steps=8", "scenario.push.start_s=2.0", "scenario.push.recovery_s=1.0",
        f"scenario.push.force_n={force}", f'scenario.push.direction="{direction}"'])
    return exp


def _messages(path: Path) -> dict[str, list]:
    """Every topic's messages, less the solver's wall-clock time."""
    reader = LogReader(path)
    return {topic: read_log(path, topic).drop(columns=["solve_time_s"], errors="ignore")
            .to_dict("records") for topic in reader.topics()}


def test_the_key_leaves_out_force_and_direction_only():
    a, b = _push_trial(60.0), _push_trial(-120.0, "y")
    assert prefix.prefix_key(a) == prefix.prefix_key(b) is not None
    other = a.model_copy(update={"seed": a.seed + 1})
    assert prefix.prefix_key(other) != prefix.prefix_key(a)
    walk, _ = load_experiment(ROOT / "experiments/walk_in_place.toml", [])
    assert prefix.prefix_key(walk) is None


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    root = tmp_path_factory.mktemp("prefix")
    prefix._kept.clear()
    run_trial(_push_trial(60.0), root / "first")  # keeps its past
    key = prefix.prefix_key(_push_trial(150.0, "y"))
    assert prefix.kept(key) is not None
    resumed = run_trial(_push_trial(150.0, "y"), root / "resumed")
    prefix._kept.clear()
    fresh = run_trial(_push_trial(150.0, "y"), root / "fresh")
    prefix._kept.clear()
    return resumed, fresh


def test_a_resumed_trial_has_the_metrics_of_one_run_from_the_start(trials):
    resumed, fresh = trials
    assert not fresh.metrics["fell"] and fresh.metrics["push_phase"] == "single_support"
    a = {k: v for k, v in resumed.metrics.items() if k not in TIMING}
    b = {k: v for k, v in fresh.metrics.items() if k not in TIMING}
    assert a == b


def test_a_resumed_trial_logs_what_one_run_from_the_start_logs(trials):
    resumed, fresh = trials
    a, b = (_messages(t.directory / "log.mcap") for t in (resumed, fresh))
    assert a.keys() == b.keys()
    for topic in a:
        assert len(a[topic]) == len(b[topic]), topic
        assert json.dumps(a[topic], default=str) == json.dumps(b[topic], default=str), topic
    config = json.loads(LogReader(resumed.directory / "log.mcap").attachment("trial.json"))
    assert config["scenario"]["push"]["force_n"] == 150.0
    assert config["scenario"]["push"]["direction"] == "y"


def test_a_past_that_cannot_be_kept_fails_no_trial(monkeypatch, tmp_path):
    def refuse(*args):
        raise TypeError("cannot copy this")

    prefix._kept.clear()
    monkeypatch.setattr(prefix.Prefix, "take", refuse)
    result = run_trial(_push_trial(60.0), tmp_path / "trial")
    assert not result.metrics["fell"]
    assert prefix.kept(prefix.prefix_key(_push_trial(60.0))) is None
    events = read_log(result.directory / "log.mcap", "/events")["message"].tolist()
    assert any("past not kept" in e for e in events)
