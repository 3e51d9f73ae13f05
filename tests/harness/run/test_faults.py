"""Fault injection: what a killed sweep, a damaged log, a blow-up and a bad sweep point
leave behind, and what the next command makes of it.

- SIGKILL in the middle of a sweep, then the same command again: the killed trial
  reads ``interrupted`` (``tmh inspect``, the next run), the manifest never lists a
  trial that did not end, and the resumed run finishes it.
- SIGTERM to the parent alone, and Ctrl-C to the process group: the run ends, the
  workers too, with the running trial ``interrupted`` and its log closed.
- A truncated, an empty and a byte-flipped log, and garbage in metrics.json, given
  to ``tmh inspect``, ``tmh report`` and ``tmh compare``: each names the file; inspect
  exits 1, report marks the damage and carries on with the rest, compare reads only
  metrics.json and says when that is unreadable.
- A simulation blow-up on COMAN: a fall, ``simulation diverged``, nothing written
  outside the run directory.
- A run-time error in one sweep point: that trial's outcome (``error`` with its
  message), the other points go on, and ``tmh run`` exits 100 + the count.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli.main import ERRORED_EXIT_BASE, app
from harness.config.files import load_experiment
from harness.report.baseline import SuiteRun, write_baseline
from harness.run.runner import run_experiments

ROOT = Path(__file__).resolve().parents[3]
SEARCH = ('search=[{metric = "max_force_positive_n", key = "scenario.push.force_n", '
          "low = 0.0, high = 800.0, resolution = 25.0}]")
SWEEP = [str(ROOT / "experiments/disturbance.toml"), "--jobs", "1",
         "--set", SEARCH, "--set", "scenario.push.recovery_s=2.0"]
#: Trials long enough that a signal sent while one records lands inside it, not
#: after its end (a short trial can finish between the check and the signal).
LONG_SWEEP = [*SWEEP[:-1], "scenario.push.recovery_s=12.0"]
runner = CliRunner()


def _records(store: Path) -> dict[Path, dict]:
    found = {}
    for path in store.glob("*/status.json"):
        try:
            found[path.parent] = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
    return found


def _running_log(store: Path) -> bool:
    """Whether a running trial has flushed a chunk of its log to disk."""
    return any(r["status"] == "running" and (d / "log.mcap").is_file()
               and (d / "log.mcap").stat().st_size > 4096
               for d, r in _records(store).items())


def _start(tmp_path: Path, argv: list[str]) -> subprocess.Popen:
    command = [sys.executable, "-m", "harness.cli", "run", *argv, "--out", str(tmp_path)]
    return subprocess.Popen(command, cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(condition, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, "the run never got there"
        time.sleep(0.02)


def test_sigkill_mid_sweep_reads_interrupted_and_resumes(tmp_path):
    store = tmp_path / "_trials"
    process = _start(tmp_path, SWEEP)
    _wait_for(lambda: sum(r["status"] == "done" for r in _records(store).values()) >= 2
              and _running_log(store))
    os.killpg(process.pid, signal.SIGKILL)  # the CLI and its worker, no cleanup at all
    process.communicate()
    killed = [d for d, r in _records(store).items() if r["status"] == "running"]
    assert len(killed) == 1  # on disk it still says running, with the dead worker's pid
    (run_dir,) = (tmp_path / "disturbance").iterdir()
    manifest = [json.loads(line) for line in (run_dir / "manifest.jsonl").read_text().splitlines()]
    assert all(e["status"] == "done" and e["reused"] is False for e in manifest)
    assert killed[0].name not in {Path(e["path"]).name for e in manifest}  # it never ended

    inspected = runner.invoke(app, ["inspect", str(killed[0])])
    assert inspected.exit_code == 1  # its log is cut short
    assert "TRUNCATED" in inspected.stdout
    assert "trial:       interrupted (its process (pid" in inspected.stdout
    assert "DAMAGED" in inspected.stderr and str(killed[0]) in inspected.stderr

    again = subprocess.run([sys.executable, "-m", "harness.cli", "run", *SWEEP, "--out",
                            str(tmp_path)], cwd=tmp_path, capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"trial {killed[0].name} was left running by a killed run" in again.stderr
    metrics = json.loads((Path(again.stdout.splitlines()[-1]) / "metrics.json").read_text())
    assert metrics["trials_reused"] >= len(manifest) and metrics["trials_errored"] == 0
    assert metrics["max_force_positive_n"] is not None
    assert {r["status"] for r in _records(store).values()} == {"done"}


@pytest.mark.parametrize("how, code", [("SIGTERM to the parent", 143),
                                       ("Ctrl-C to the group", 130)])
def test_sigterm_and_ctrl_c_end_the_run_and_its_workers(tmp_path, how, code):
    store = tmp_path / "_trials"
    process = _start(tmp_path, LONG_SWEEP)
    _wait_for(lambda: _running_log(store))
    if how == "SIGTERM to the parent":
        os.kill(process.pid, signal.SIGTERM)  # the parent must stop its workers itself
    else:
        os.killpg(process.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    assert "run the same command again to resume" in stderr and "Traceback" not in stderr
    interrupted = [d for d, r in _records(store).items() if r["status"] == "interrupted"]
    records = _records(store)
    assert interrupted and not [r for r in records.values() if r["status"] == "running"], records
    for trial in interrupted:  # the footer was written: a complete, CRC-valid file
        result = runner.invoke(app, ["inspect", str(trial / "log.mcap")])
        assert result.exit_code == 0, result.output
        assert "complete, CRCs ok" in result.stdout and "trial:       interrupted" in result.stdout
    assert not list(tmp_path.glob("disturbance/*/metrics.json"))  # no result claimed


def test_a_worker_killed_alone_is_replaced_and_its_trial_rerun(tmp_path):
    store = tmp_path / "_trials"
    process = _start(tmp_path, SWEEP)
    _wait_for(lambda: _running_log(store))
    (worker,) = {r["pid"] for r in _records(store).values() if r["status"] == "running"}
    os.kill(worker, signal.SIGKILL)  # the worker, not the run
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    metrics = json.loads((Path(stdout.splitlines()[-1]) / "metrics.json").read_text())
    assert metrics["trials_errored"] == 0 and metrics["max_force_positive_n"] is not None
    assert {r["status"] for r in _records(store).values()} == {"done"}


# --- damaged logs and metrics ----------------------------------------------------------

@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    """A finished run of two trials (both models), and a baseline made from it."""
    root = tmp_path_factory.mktemp("runs")
    path = ROOT / "experiments/tracking.toml"
    overrides = ["scenario.n_steps=1", "scenario.settle_s=0.1", 'compare=["three_mass", "lipm"]']
    exp, data = load_experiment(path, overrides)
    text = path.read_text() + "\n# overrides: " + " ".join(overrides) + "\n"
    (run,) = run_experiments([(exp, data, text)], root, jobs=2)
    baseline = root.parent / "baseline"
    write_baseline([run], baseline, "test", [SuiteRun("experiments/tracking.toml", path,
                                                      tuple(overrides))])
    shutil.copy(ROOT / "reports/baseline/tolerances.toml", baseline)
    return run


def _truncate(log: Path) -> None:
    log.write_bytes(log.read_bytes()[: int(0.6 * log.stat().st_size)])


def _empty(log: Path) -> None:
    log.write_bytes(b"")


def _flip(log: Path) -> None:
    data = bytearray(log.read_bytes())
    data[len(data) // 3] ^= 0xFF  # inside a compressed chunk
    log.write_bytes(bytes(data))


def _damaged_copy(small_run: Path, tmp_path: Path, damage) -> tuple[Path, Path]:
    """A copy of the run and its store with the three-mass trial's log damaged."""
    shutil.copytree(small_run.parent.parent, tmp_path / "runs")
    run = tmp_path / "runs" / small_run.relative_to(small_run.parent.parent)
    entries = [json.loads(line) for line in (run / "manifest.jsonl").read_text().splitlines()]
    victim = next(e for e in entries if e["model"] == "three_mass")
    log = tmp_path / "runs" / victim["path"] / "log.mcap"
    damage(log)
    return run, log


@pytest.mark.parametrize("damage, problem", [(_truncate, "truncated"), (_empty, "empty file"),
                                             (_flip, "corrupt")], ids=["truncated", "empty",
                                                                       "flipped"])
def test_a_damaged_log_is_named_by_inspect_report_and_compare(small_run, tmp_path, damage,
                                                              problem):
    run, log = _damaged_copy(small_run, tmp_path, damage)
    inspected = runner.invoke(app, ["inspect", str(log)])
    assert inspected.exit_code == 1 and "Traceback" not in inspected.output
    assert f"DAMAGED: {log}" in inspected.stderr
    assert problem in inspected.output.lower() or problem.upper() in inspected.output

    reported = runner.invoke(app, ["report", str(run), "--runs", str(tmp_path / "runs")])
    assert reported.exit_code == 1, reported.output  # written, and the damage said
    assert f"DAMAGED: {log}" in reported.stderr
    text = (run / "report" / "report.md").read_text()
    assert "## Damaged files" in text and str(log) in text
    assert (run / "report" / "figures" / "zmp.png").is_file()  # the other model's trial

    compared = runner.invoke(app, ["compare", str(run), "--baseline",
                                   str(small_run.parent.parent.parent / "baseline")])
    assert compared.exit_code == 0, compared.output  # compare reads metrics.json, not logs
    assert "0 outside tolerance" in compared.stdout


@pytest.mark.parametrize("garbage", [b"", b"{not json", b"[1, 2]", b"\xff\xfe"],
                         ids=["empty", "not json", "a list", "binary"])
def test_garbage_in_metrics_json_is_named_and_the_rest_goes_on(small_run, tmp_path, garbage):
    shutil.copytree(small_run.parent.parent, tmp_path / "runs")
    run = tmp_path / "runs" / small_run.relative_to(small_run.parent.parent)
    good = tmp_path / "runs" / "tracking" / "20000101T000000-copy"
    shutil.copytree(run, good)
    (run / "metrics.json").write_bytes(garbage)
    reported = runner.invoke(app, ["report", str(run), str(good), "--runs",
                                   str(tmp_path / "runs")])
    assert reported.exit_code == 1 and "Traceback" not in reported.output
    assert f"DAMAGED: {run / 'metrics.json'}" in reported.stderr
    assert (good / "report" / "report.md").is_file()
    compared = runner.invoke(app, ["compare", str(run), str(good), "--baseline",
                                   str(small_run.parent.parent.parent / "baseline")])
    assert compared.exit_code == 2 and "Traceback" not in compared.output
    assert f"UNREADABLE: {run / 'metrics.json'}" in compared.stderr
    assert "metrics compared, 0 outside tolerance" in compared.stdout  # the good one


# --- a blow-up and a run-time error ----------------------------------------------------

def test_a_simulation_blow_up_is_a_fall_and_writes_nothing_outside_the_run(tmp_path,
                                                                          monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo's default handler wrote MUJOCO_LOG.TXT here
    result = runner.invoke(app, [
        "run", str(ROOT / "experiments/walk_forward.toml"), "--jobs", "1", "--out", "runs",
        "--set", "scenario.n_steps=4", "--set", "scenario.push.force_n=1e9",
        "--set", "scenario.push.start_s=1.0", "--set", "scenario.push.recovery_s=1.0"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs"]
    metrics = json.loads((Path(result.stdout.splitlines()[-1]) / "metrics.json").read_text())
    assert metrics["fell"] is True and metrics["fall_reason"] == "simulation diverged"
    assert metrics["duration_s"] == pytest.approx(1.0, abs=0.03)  # the push, not a reset
    assert metrics["distance_walked_m"] < 0.5  # no jump to MuJoCo's reset pose


def test_the_backend_keeps_the_last_sane_state_when_it_diverges():
    import numpy as np

    from walking.sim.mujoco.humanoid import DIVERGED, MujocoHumanoid
    from walking.sim.mujoco.names import STAND_KEYFRAME

    robot = MujocoHumanoid()
    q = robot.reset(STAND_KEYFRAME).joint_positions
    robot.set_push(0.05, 1.0, [1e9, 0.0, 0.0])
    before = robot.step(q, 0.04)
    assert robot.fallen() is None and not robot.diverged
    after = robot.step(q, 0.02)
    assert robot.diverged and robot.fallen() == DIVERGED
    assert after.time == before.time  # restored, not reset to 0
    np.testing.assert_array_equal(after.true_com, before.true_com)
    assert np.isfinite(robot.data.qpos).all()


def test_a_run_time_error_in_one_sweep_point_is_that_trials_outcome(tmp_path, monkeypatch):
    """A planner error that validation did not foresee: here its path checks are off."""
    from harness.config import preflight

    monkeypatch.setattr(preflight, "check_trial", lambda trial, source: None)
    result = runner.invoke(app, [
        "run", str(ROOT / "experiments/path.toml"), "--out", str(tmp_path), "--jobs", "2",
        "--set", "scenario.obstacles=[]", "--set", "scenario.settle_s=0.1",
        "--set", 'sweep={"scenario.goal" = [[0.6, -0.5], [9.0, 9.0], [0.3, 0.4]]}'])
    assert result.exit_code == ERRORED_EXIT_BASE + 1, result.output  # one trial errored
    assert "Traceback" not in result.output and "1 trial(s) errored" in result.stderr
    run = Path(result.stdout.splitlines()[-1])
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["trials_errored"] == 1 and metrics["trials_run"] == 2
    bad, = [r for r in metrics["results"] if r.get("error")]
    assert bad["point"] == {"scenario.goal": [9.0, 9.0]} and bad["status"] == "error"
    assert bad["error"].startswith("NoPathFound: goal (9.0, 9.0) is outside the grid")
    assert any(bad["error"] in w for w in metrics["warnings"])
    assert all(r["reached_goal"] for r in metrics["results"] if not r.get("error"))
    entries = [json.loads(line) for line in (run / "manifest.jsonl").read_text().splitlines()]
    failed, = [e for e in entries if e["status"] == "error"]
    status = json.loads((tmp_path / failed["path"] / "status.json").read_text())
    assert status["status"] == "error" and status["error"] == bad["error"]
    assert "Traceback" in status["traceback"]
    report = runner.invoke(app, ["report", str(run), "--runs", str(tmp_path)])
    assert report.exit_code == 0, report.output
    assert "## Trials that errored" in (run / "report" / "report.md").read_text()
