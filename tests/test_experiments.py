"""Every experiment file smoke-runs briefly, and the Sect. 7.1 acceptance checks hold.

The acceptance checks are those of the walking-core issue, on the proposed
three-mass framework; the LIPM baseline runs the same trials and reports its
metrics, whatever they are (no test asserts that either model wins or loses).
"""

import json
from pathlib import Path

import pytest
from mcap.reader import make_reader

from harness.config.files import load_experiment
from harness.config.schema import MODELS
from harness.run.runner import run_experiment

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = sorted((ROOT / "experiments").glob("[!_]*.toml"))  # not the bases

#: Overrides that make each experiment short enough for a smoke run.
SHORT_WALK = ["scenario.n_steps=1", "scenario.settle_s=0.2"]
SHORT_SEARCH = [
    "scenario.push.start_s=1.0", "scenario.push.recovery_s=0.4",
    'search=[{metric = "max_force_positive_n", key = "scenario.push.force_n", '
    "low = 0.0, high = 40.0, resolution = 20.0}]"]
SHORT_TERRAIN_SEARCH = [
    'search=[{metric = "max_tile_height_m", key = "scenario.terrain.max_height_m", '
    "low = 0.025, high = 0.035, resolution = 0.01}]"]
SHORT = {
    "path": ["scenario.goal=[0.6, -0.5]", "scenario.obstacles=[]", "scenario.settle_s=0.2"],
    # a small disk: 5 m round at 0.25 m steps
    "disk": ["search=[]", "scenario.disk_radius_m=0.3", "scenario.center_distance_m=0.7",
             "scenario.keep_distance_m=0.8", "scenario.step_length_m=0.25",
             "scenario.max_turn_rad=0.5", "scenario.settle_s=0.2"],
    "omni": ["search=[]", "scenario.end_s=2.0", "scenario.settle_s=0.2",
             "scenario.schedule=[{start_s = 0.0}, {start_s = 0.8, x_m = 0.1, y_m = 0.02}]"],
}


def short_overrides(exp) -> list[str]:
    """Overrides that keep the experiment's features but make it brief."""
    s = exp.scenario
    out = ["sweep={}"] if exp.sweep else []
    if s.kind != "walk":
        return out + SHORT[s.kind]
    if s.terrain is not None:  # a 0.4 m square of tiles, crossed in 7 steps
        out += ["scenario.n_steps=7", "scenario.terrain.size_m=0.4",
                "scenario.terrain.tile_m=0.2", "scenario.settle_s=0.2"]
        return out + (SHORT_TERRAIN_SEARCH if exp.search else [])
    out += SHORT_WALK
    if s.push_ramp is not None:
        out += ["scenario.push_ramp.start_s=1.6", "scenario.push_ramp.period_s=0.5"]
    return out + (SHORT_SEARCH if exp.search else [])


def run(path: Path, tmp_path: Path, overrides: list[str]) -> tuple[dict, Path]:
    exp, data = load_experiment(path, overrides)
    directory = run_experiment(exp, data, path.read_text(), tmp_path, jobs=1)
    return json.loads((directory / "metrics.json").read_text()), directory


#: The experiments of the paper's Table 2.
TABLE2 = ("disk", "omni", "push", "push_phases", "terrain")


@pytest.mark.parametrize("name", TABLE2)
def test_table2_files_run_every_model_with_table1_output_weights(name):
    """No Table 2 file weights the legs differently from the ZMP, and every model
    runs its trials: the comparison is one file, one set of settings."""
    exp, _ = load_experiment(ROOT / "experiments" / f"{name}.toml")
    w = exp.controller.weights
    assert w.stance == w.swing == w.zmp
    assert w.stance_jerk == w.torso_jerk == w.swing_jerk
    assert sorted(exp.compare) == sorted(MODELS)


@pytest.mark.parametrize("name", ["terrain", "terrain_ablation", "terrain_search"])
def test_the_terrain_plan_outlasts_the_task(name):
    """Success on the tiles is balance and the task, not step accuracy: the plan
    carries the robot out of the square even with every step a quarter short
    (terrain.toml's rule; the COM starts at x = 0)."""
    exp, _ = load_experiment(ROOT / "experiments" / f"{name}.toml")
    s, t = exp.scenario, exp.scenario.terrain
    assert 0.75 * s.n_steps * s.step_length_m > t.start_x_m + t.size_m


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.stem)
def test_smoke(path, model, tmp_path):
    exp, _ = load_experiment(path)
    metrics, directory = run(path, tmp_path, short_overrides(exp)
                             + [f"model={model}", f'compare=["{model}"]'])
    assert metrics["model"] == model and isinstance(metrics["succeeded"], bool)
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
    """The paper's claim on its own plant (free legs): the ZMP always inside the
    support polygon; on legs that follow their feet it stays within the margin."""
    metrics, _ = run(ROOT / "experiments/tracking.toml", tmp_path, ["plant.free_legs=true"])
    assert metrics["fell"] is False
    assert metrics["zmp_max_violation_m"] <= 1e-3
    bound, _ = run(ROOT / "experiments/tracking.toml", tmp_path / "bound", [])
    assert bound["fell"] is False
    assert bound["zmp_max_violation_m"] <= 0.01


def test_noise_acceptance(tmp_path):
    metrics, _ = run(ROOT / "experiments/noise.toml", tmp_path, [])
    assert metrics["measurement_noise_rms_m"] > 0.01
    assert metrics["estimate_rms_error_m"] < metrics["measurement_noise_rms_m"]


def test_path_acceptance(tmp_path):
    metrics, _ = run(ROOT / "experiments/path.toml", tmp_path, [])
    assert metrics["reached_goal"] is True
    assert metrics["footsteps_in_obstacles"] == 0
    assert metrics["n_footsteps"] > 20
