"""Every experiment file smoke-runs briefly, and the Sect. 7.1 acceptance checks hold.

The acceptance checks are those of the walking-core issue, on the proposed
three-mass framework; the LIPM baseline runs the same trials and reports its
metrics, whatever they are (no test asserts that either model wins or loses).
"""

import json
from pathlib import Path

import pytest
from mcap.reader import make_reader

from harness.config import load_experiment
from harness.runner import run_experiment

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = sorted((ROOT / "experiments").glob("*.toml"))

#: Overrides that make each experiment short enough for a smoke run.
SHORT_WALK = ["scenario.n_steps=1", "scenario.settle_s=0.2"]
SHORT = {
    "walk": SHORT_WALK,
    "search": SHORT_WALK + [
        "scenario.push.start_s=1.0", "scenario.push.recovery_s=0.4",
        'search=[{metric = "max_force_positive_n", key = "scenario.push.force_n", '
        "low = 0.0, high = 40.0, resolution = 20.0}]"],
    "path": ["scenario.goal=[0.6, -0.5]", "scenario.obstacles=[]", "scenario.settle_s=0.2"],
}


def run(path: Path, tmp_path: Path, overrides: list[str]) -> tuple[dict, Path]:
    exp, data = load_experiment(path, overrides)
    directory = run_experiment(exp, data, path.read_text(), tmp_path, jobs=1)
    return json.loads((directory / "metrics.json").read_text()), directory


@pytest.mark.parametrize("model", ["three_mass", "lipm"])
@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.stem)
def test_smoke(path, model, tmp_path):
    exp, _ = load_experiment(path)
    kind = "search" if exp.search else exp.scenario.kind
    metrics, directory = run(path, tmp_path, SHORT[kind] + [f"model={model}"])
    assert metrics["model"] == model
    for key in ("fell", "duration_s", "zmp_max_violation_m", "zmp_rms_error_m",
                "mpc_solve_ms_median", "mpc_solve_ms_p99", "mpc_slack_active_cycles"):
        assert key in metrics
    logs = [tmp_path / json.loads(line)["path"] / "log.mcap"
            for line in (directory / "manifest.jsonl").read_text().splitlines()]
    assert logs
    for log in logs:
        with open(log, "rb") as f:
            assert make_reader(f, validate_crcs=True).get_summary().statistics.message_count > 0


def test_tracking_acceptance(tmp_path):
    metrics, _ = run(ROOT / "experiments/tracking.toml", tmp_path, [])
    assert metrics["fell"] is False
    assert metrics["zmp_max_violation_m"] <= 1e-3


def test_noise_acceptance(tmp_path):
    metrics, _ = run(ROOT / "experiments/noise.toml", tmp_path, [])
    assert metrics["measurement_noise_rms_m"] > 0.01
    assert metrics["estimate_rms_error_m"] < metrics["measurement_noise_rms_m"]


def test_path_acceptance(tmp_path):
    metrics, _ = run(ROOT / "experiments/path.toml", tmp_path, [])
    assert metrics["reached_goal"] is True
    assert metrics["footsteps_in_obstacles"] == 0
    assert metrics["n_footsteps"] > 20
