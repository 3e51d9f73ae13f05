"""The stored baseline: the suite reproduces it, and a tampered baseline fails compare."""

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.baseline import compare_run, run_suite
from harness.cli import app

ROOT = Path(__file__).resolve().parents[2]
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
