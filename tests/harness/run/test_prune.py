"""Pruning the runs removes old run directories and the store trials no kept run
lists, and keeps the newest runs, this code's runs and busy trials."""

import json
import os
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli.main import app
from harness.log.provenance import code_fingerprint
from harness.run.prune import RECENT_S, prune, prune_plan


def _trial(root: Path, name: str, status: str = "done", age_s: float = 2 * RECENT_S) -> str:
    trial = root / "_trials" / name
    trial.mkdir(parents=True)
    (trial / "status.json").write_text(json.dumps({"status": status}))
    (trial / "log.mcap").write_bytes(b"x" * 1000)
    old = time.time() - age_s
    for f in trial.iterdir():
        os.utime(f, (old, old))
    return f"_trials/{name}"


def _run(root: Path, experiment: str, stamp: str, trials: list[str], current: bool) -> Path:
    run = root / experiment / f"{stamp}-three_mass"
    run.mkdir(parents=True)
    (run / "manifest.jsonl").write_text("".join(
        json.dumps({"job": k, "path": path, "status": "done"}) + "\n"
        for k, path in enumerate(trials)))
    provenance = code_fingerprint() if current else {"code_sha256": "an older code"}
    (run / "provenance.json").write_text(json.dumps(provenance))
    return run


@pytest.fixture
def runs(tmp_path):
    a, b, c, d = (_trial(tmp_path, n) for n in "abcd")
    running = _trial(tmp_path, "e", status="running")
    recent = _trial(tmp_path, "f", age_s=60.0)
    shared = _trial(tmp_path, "g")
    dirs = {
        "old": _run(tmp_path, "disk", "20261201T000000", [a, shared], current=False),
        "older_current": _run(tmp_path, "disk", "20261202T000000", [b], current=True),
        "middle": _run(tmp_path, "disk", "20261203T000000", [c], current=False),
        "newest": _run(tmp_path, "disk", "20261204T000000", [shared], current=False),
        "omni": _run(tmp_path, "omni", "20261201T000000", [d], current=False),
    }
    return tmp_path, dirs, {"a": a, "b": b, "c": c, "d": d, "e": running, "f": recent,
                            "g": shared}


def test_the_plan_keeps_the_newest_runs_this_codes_runs_and_their_trials(runs):
    root, dirs, trials = runs
    plan = prune_plan(root, keep=1)
    assert sorted(plan.runs) == sorted([dirs["old"], dirs["middle"]])
    # a's and c's runs go; b (this code's run), d (omni's newest), e (running),
    # f (recent) and g (also in the newest disk run) stay
    assert sorted(p.name for p in plan.trials) == ["a", "c"]
    assert (plan.kept_runs, plan.kept_trials) == (3, 5)
    assert plan.size_bytes >= 2000
    prune(plan)
    assert not dirs["old"].exists() and not (root / trials["a"]).exists()
    assert dirs["newest"].exists() and (root / trials["g"]).exists()
    assert (root / trials["e"]).exists() and (root / trials["f"]).exists()


def test_keeping_none_keeps_only_this_codes_runs(runs):
    root, dirs, _ = runs
    plan = prune_plan(root, keep=0)
    assert dirs["older_current"] not in plan.runs
    assert {dirs["old"], dirs["middle"], dirs["newest"], dirs["omni"]} == set(plan.runs)
    assert sorted(p.name for p in plan.trials) == ["a", "c", "d", "g"]


def test_the_command_says_what_it_would_remove_and_removes_only_with_yes(runs):
    root, dirs, _ = runs
    runner = CliRunner()
    said = runner.invoke(app, ["prune", "--runs", str(root)])
    assert said.exit_code == 0, said.output
    assert "would remove 2 run directories and 2 store trials" in said.output
    assert dirs["old"].exists()
    done = runner.invoke(app, ["prune", "--runs", str(root), "--yes"])
    assert done.exit_code == 0 and "removed 2 run directories" in done.output
    assert not dirs["old"].exists() and dirs["newest"].exists()


def test_a_missing_runs_directory_is_a_clear_error(tmp_path):
    result = CliRunner().invoke(app, ["prune", "--runs", str(tmp_path / "nowhere")])
    assert result.exit_code == 2 and "not a directory" in result.output
    with pytest.raises(ValueError, match="keep"):
        prune_plan(tmp_path, keep=-1)
