"""The stored baseline: the suite reproduces it, a tampered baseline fails compare, another
config is not compared, and the README's baseline workflow exits 0 as written."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli.main import app
from harness.config.files import load_experiment
from harness.report.baseline import compare_run, run_suite
from harness.run.runner import run_experiment

ROOT = Path(__file__).resolve().parents[3]
BASELINE = ROOT / "reports" / "baseline"


@pytest.fixture(scope="module")
def suite_runs(tmp_path_factory):
    return run_suite(BASELINE / "suite.toml", tmp_path_factory.mktemp("runs"), jobs=2)


def test_the_suite_reproduces_the_stored_baseline(suite_runs):
    checks = [c for run in suite_runs for c in compare_run(run, BASELINE)]
    compared = [c for c in checks if c.tolerance != "ignored"]
    assert len(compared) > 40
    assert [c for c in checks if not c.ok] == []
    result = CliRunner().invoke(
        app, ["compare", *map(str, suite_runs), "--baseline", str(BASELINE)])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("metric, change", [
    ("zmp_rms_error_m", lambda v: v * 1.01 + 1e-3),
    ("fell", lambda v: not v),
    ("max_force_positive_n", lambda v: None if v is None else v + 50.0),
])
def test_a_tampered_baseline_fails(suite_runs, tmp_path, metric, change):
    tampered = tmp_path / "baseline"
    shutil.copytree(BASELINE, tampered)
    for path in tampered.glob("*.json"):
        data = json.loads(path.read_text())
        for result in data.get("results", []):
            if result["model"] == "three_mass" and metric in result:
                result[metric] = change(result[metric])
        path.write_text(json.dumps(data))
    checks = [c for run in suite_runs for c in compare_run(run, tampered)]
    assert any(c.metric == metric and not c.ok for c in checks)
    result = CliRunner().invoke(
        app, ["compare", *map(str, suite_runs), "--baseline", str(tampered)])
    assert result.exit_code == 1
    assert "REGRESSION" in result.stdout


def test_a_missing_baseline_file_fails(suite_runs, tmp_path):
    (tmp_path / "tolerances.toml").write_text((BASELINE / "tolerances.toml").read_text())
    checks = compare_run(suite_runs[0], tmp_path)
    assert not checks[0].ok


def _readme_workflow() -> str:
    """The bash block that follows the README's sentence on the baseline workflow."""
    text = (ROOT / "README.md").read_text()
    after = text[text.index("runs verbatim on the real experiment"):]
    start = after.index("```bash\n") + len("```bash\n")
    return after[start:after.index("```", start)]


def test_the_readme_baseline_workflow_exits_0_verbatim(tmp_path):
    """On a checkout as it is: the README's commands, in a directory holding only the
    repository's experiments and baseline (its runs go there, not into the tree)."""
    for name in ("experiments", "reports"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(["bash", "-euo", "pipefail", "-c", _readme_workflow()], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "metrics compared, 0 outside tolerance" in done.stdout
    assert "REGRESSION" not in done.stdout and "config differs" not in done.stdout


def test_another_config_is_listed_not_a_regression(tmp_path):
    path = ROOT / "experiments/tracking.toml"
    exp, data = load_experiment(path)  # five steps, one model: not the baseline's config
    run = run_experiment(exp, data, path.read_text(), tmp_path, jobs=1)
    result = CliRunner().invoke(app, ["compare", str(run), "--baseline", str(BASELINE)])
    assert result.exit_code == 0, result.output
    assert "REGRESSION" not in result.stdout
    assert "config differs from the baseline's: not compared" in result.stdout
    assert "not in this run, which has another config" in result.stdout  # the lipm result
    assert "tracking: the baseline's run is: tmh run experiments/tracking.toml" in result.stdout
    assert "0 metrics compared" in result.stdout


def test_a_coarser_searchs_first_failure_is_another_trial_not_a_regression():
    """Same limit, but the coarse search's smallest failure lies further up (200 N
    against the fine search's 170): that failure is another trial, not compared;
    the trial at the limit is the same and is."""
    from harness.report.baseline import _entries

    def result(first_failure: float, distance: float) -> dict:
        return {"model": "lipm", "max_force_n": 160.0, "max_force_n_resolution": 10.0,
                "max_force_n_at_limit": {"value": 160.0, "distance_walked_m": 1.0},
                "max_force_n_first_failure": {"value": first_failure,
                                              "distance_walked_m": distance}}

    fine, coarse = result(170.0, 0.9), result(200.0, 0.7)
    entries = {metric: comparable for metric, _, _, comparable in _entries(fine, coarse)}
    assert entries["max_force_n_at_limit.distance_walked_m"]
    assert not entries["max_force_n_first_failure.distance_walked_m"]
    same = {metric: comparable for metric, _, _, comparable in _entries(fine, fine)}
    assert same["max_force_n_first_failure.distance_walked_m"]


def test_a_regression_names_the_trial_it_is_in():
    """Failing rows sit under a line naming their result's sweep point, once per
    result, so a sweep's regression says which trial moved."""
    from harness.report.baseline import Check, format_checks

    point = '{"scenario.terrain.tile_m": 0.2, "seed": 3}'
    checks = [Check("terrain", "lipm", point, "fell", False, True, "exact", False),
              Check("terrain", "lipm", point, "succeeded", True, False, "exact", False),
              Check("terrain", "lipm", '{"seed": 4}', "fell", False, False, "exact", True)]
    lines = format_checks(checks).splitlines()
    assert lines[1].split() == ["terrain", "lipm", "at", *point.split()]
    assert [line.split()[2] for line in lines[2:4]] == ["fell", "succeeded"]
    assert lines[4] == "3 metrics compared, 2 outside tolerance"  # seed 4 passed: no line


def test_provenance_is_taken_before_the_baseline_files_are_written(suite_runs, tmp_path,
                                                                  monkeypatch):
    # git_dirty must describe the tree the runs came from, not the files the
    # command itself is about to write
    from harness.report import baseline as module

    out = tmp_path / "baseline"
    seen = []
    monkeypatch.setattr(module, "provenance",
                        lambda seed: seen.append(sorted(p.name for p in out.glob("*"))) or {})
    suite = [module.SuiteRun(f"run {i}", Path(run), ()) for i, run in enumerate(suite_runs)]
    module.write_baseline(list(suite_runs), out, "test", suite)
    assert seen == [[]]
    assert (out / "provenance.json").exists()
