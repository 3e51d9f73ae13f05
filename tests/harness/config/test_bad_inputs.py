"""Malformed and extreme configs, as a new user writes them: each stops before any work.

Every case goes through ``tmh run`` (Typer's CliRunner, in a temporary working
directory): exit 2, a message naming the file and the dotted key, no traceback, and
nothing written (no runs directory, no file in the working directory). The README
states how many cases there are (``test_the_readme_counts_these_cases``).
"""

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli.main import app

ROOT = Path(__file__).resolve().parents[3]
EXPERIMENTS = ROOT / "experiments"

SEARCH = ('search=[{{metric = "{metric}", key = "scenario.push.force_n", low = {low}, '
          'high = {high}, resolution = {resolution}}}]')
WALL = 'scenario.obstacles=[{center = [1.5, 0.75], size = [0.2, 10.0]}]'  # splits the map

#: (experiment file, overrides, the dotted key the message must name).
CASES = [
    # keys and types
    ("tracking", ["scenario.n_stepz=3"], "scenario.n_stepz"),
    ("tracking", ["controller.horizon=\"80\""], "controller.horizon"),
    ("tracking", ["controller.horizon=0"], "controller.horizon"),
    ("tracking", ["controller.horizon=1001"], "controller.horizon"),
    ("tracking", ["controller.control_moves=100"], "controller.control_moves"),
    ("tracking", ["controller.solver=\"nosuch\""], "controller.solver"),
    ("tracking", ["controller.weights.zmp=-1"], "controller.weights.zmp"),
    ("tracking", ["controller.weights.stance_jerk=0"], "controller.weights.stance_jerk"),
    ("tracking", ["controller.soft_zmp=\"yes\""], "controller.soft_zmp"),
    ("tracking", ["controller.control_dt_s=0"], "controller.control_dt_s"),
    ("tracking", ["controller.control_dt_s=0.015"], "gait.initialize_s"),
    ("tracking", ["controller.nope=1"], "controller.nope"),
    ("tracking", ["estimator.jerk_std=0"], "estimator.jerk_std"),
    ("tracking", ["estimator.measure_zmp=1"], "estimator.measure_zmp"),
    ("tracking", ["estimator.measurement_std_m=nan"], "estimator.measurement_std_m"),
    ("tracking", ["gait.zmp_scale=1.5"], "gait.zmp_scale"),
    ("tracking", ["gait.single_support_s=0.61"], "gait.single_support_s"),
    ("tracking", ["gait.start_s=-1"], "gait.start_s"),
    ("tracking", ["gait.foot_length_m=inf"], "gait.foot_length_m"),
    ("tracking", ["gait.half_width_m=\"0.1\""], "gait.half_width_m"),
    ("tracking", ["gait.half_width_m.x=1"], "gait.half_width_m.x"),
    ("tracking", ["plant.physics_dt_s=0.003"], "plant.physics_dt_s"),
    ("tracking", ["plant.noise_std_m=-1"], "plant.noise_std_m"),
    ("tracking", ["plant.fall.zmp_margin_m=0"], "plant.fall.zmp_margin_m"),
    ("tracking", ["plant.leg_mass_kg=true"], "plant.leg_mass_kg"),
    ("tracking", ["plant.kind=\"robot\""], "plant"),
    ("tracking", ["model=\"cart\""], "model"),
    ("tracking", ["compare=[\"three_mass\", \"cart\"]"], "compare.1"),
    ("tracking", ["seed=-1"], "seed"),
    ("tracking", ["seed=1.5"], "seed"),
    ("tracking", ["name=\"bad name\""], "name"),
    ("tracking", ["recording.enabled=\"yes\""], "recording.enabled"),
    ("tracking", ["recording.plant_decimation=0"], "recording.plant_decimation"),
    ("tracking", ["recording.flush_every_s=0"], "recording.flush_every_s"),
    # sweeps and searches
    ("tracking", ["sweep={seed=[]}"], "sweep.seed"),
    ("tracking", ["sweep={\"scenario.n_stepz\" = [1]}"], "scenario.n_stepz"),
    ("tracking", ["sweep={\"scenario.n_steps\" = [1, -1]}"], "scenario.n_steps"),
    ("tracking", ["sweep={seed = 3}"], "sweep.seed"),
    ("disturbance", [SEARCH.format(metric="a", low=0, high=0, resolution=1)], "search.0"),
    ("disturbance", [SEARCH.format(metric="a", low=0, high=10, resolution=0)],
     "search.0.resolution"),
    ("disturbance", [SEARCH.format(metric="Bad-Name", low=0, high=10, resolution=1)],
     "search.0.metric"),
    ("disturbance", ['search=[{metric = "a", low = 0, high = 1, resolution = 1}]'],
     "search.0.key"),
    ("disturbance", ['search=[{metric = "a", key = "scenario.nope", low = 0, high = 1, '
                     "resolution = 1}]"], "scenario.nope"),
    ("disturbance", ["sweep={seed = " + str(list(range(600))) + "}",
                     SEARCH.format(metric="a", low=0, high=1000, resolution=0.001)], "sweep"),
    # walks and pushes
    ("tracking", ["scenario.kind=\"fly\""], "scenario"),
    ("tracking", ["scenario.n_steps=1001"], "scenario.n_steps"),
    ("tracking", ["scenario.n_steps=2.5"], "scenario.n_steps"),
    ("tracking", ["scenario.n_steps=1000"], "scenario.n_steps"),  # 1000 s simulated
    ("tracking", ["scenario.turn_rad_per_step=0.6"], "scenario.turn_rad_per_step"),
    ("tracking", ["scenario.lateral_m=0.2"], "scenario.lateral_m"),
    ("tracking", ["scenario.step_length_m=-0.1"], "scenario.step_length_m"),
    ("tracking", ["scenario.push={force_n = 1.0, duration_s = 0.0}"], "scenario.push.duration_s"),
    ("disturbance", ["scenario.push.direction=\"z\""], "scenario.push.direction"),
    ("disturbance", ["scenario.push.recovery_s=1000"], "scenario.push.recovery_s"),
    ("disturbance", ["scenario.push.force_n=\"big\""], "scenario.push.force_n"),
    ("disturbance", ["scenario.push_ramp={start_s = 1.0}"], "scenario.push_ramp"),
    ("push_phases", ["scenario.push.phase=\"never\""], "scenario.push.phase"),
    ("push_phases", ["scenario.push.start_s=100"], "scenario.push.phase"),
    ("push", ["scenario.push_ramp.switch_n=50"], "scenario.push_ramp.switch_n"),
    ("push", ["scenario.push_ramp.duration_s=9"], "scenario.push_ramp.duration_s"),
    ("push", ["scenario.push_ramp.max_n=10"], "scenario.push_ramp.max_n"),
    # terrain
    ("tracking", ["scenario.terrain={}"], "scenario.terrain"),
    ("terrain", ["sweep={\"scenario.terrain.tile_m\" = [0.01]}"], "scenario.terrain.tile_m"),
    ("terrain", ["sweep={}", "scenario.terrain.tile_m=0.3"], "scenario.terrain.size_m"),
    ("terrain", ["sweep={}", "scenario.terrain.max_height_m=0.01"],
     "scenario.terrain.max_height_m"),
    ("terrain", ["sweep={}", "scenario.n_steps=3"], "scenario.n_steps"),
    ("terrain", ["sweep={}", "scenario.terrain.ground_height_m=0.03"],
     "scenario.terrain.ground_height_m"),
    # the disk and the omnidirectional schedule
    ("disk", ["search=[]", "scenario.disk_radius_m=2.0"], "scenario.disk_radius_m"),
    ("disk", ["search=[]", "scenario.keep_distance_m=1.0"], "scenario.keep_distance_m"),
    ("disk", ["search=[]", "scenario.max_turn_rad=0.6"], "scenario.max_turn_rad"),
    ("disk", ["search=[]", "scenario.keep_distance_m=50", "scenario.center_distance_m=49"],
     "scenario.keep_distance_m"),  # a 314 m lap
    ("omni", ["search=[]", "sweep={}", "scenario.scale_factor=6"], "scenario.scale_factor"),
    ("omni", ["search=[]", "sweep={}", "scenario.scale_factor=4.5"], "scenario.scale_factor"),
    ("omni", ["search=[]", "sweep={}", "scenario.end_s=1e6"], "scenario.end_s"),
    ("omni", ["search=[]", "sweep={}", "scenario.filter_gain=0"], "scenario.filter_gain"),
    ("omni", ["search=[]", "sweep={}", "scenario.schedule=[{start_s = 2.0}, {start_s = 1.0}]"],
     "scenario.schedule"),
    # paths
    ("path", ["scenario.goal=[2.3, 0.5]"], "scenario.goal"),  # inside an obstacle
    ("path", ["scenario.goal=[9.0, 9.0]"], "scenario.goal"),  # outside the map
    ("path", ["scenario.start=[0.8, 0.2]"], "scenario.start"),
    ("path", [WALL], "scenario.goal"),  # unreachable
    ("path", ["scenario.cell_size_m=0.0005"], "scenario.cell_size_m"),
    ("path", ["scenario.bounds=[1.0, 1.0, 0.0, 0.0]"], "scenario.bounds"),
    ("path", ["scenario.obstacles=[{center = [1.0, 1.0], size = [0.1, 0.1], radius = 0.1}]"],
     "scenario.obstacles.0"),
    ("path", ["scenario.obstacles=[{center = [1.0, 1.0], radius = -1.0}]"],
     "scenario.obstacles.0.radius"),
    ("path", ["scenario.inflation=0.5"], "scenario.inflation"),
    ("path", ["scenario.inflation=inf"], "scenario.inflation"),
    # the humanoid
    ("walk_forward", ["plant.ik_substeps=0"], "plant.ik_substeps"),
    ("walk_forward", ["plant.tilt_gain=-1"], "plant.tilt_gain"),
    ("walk_forward", ["plant.feedforward=\"full\""], "plant.feedforward"),
    ("walk_forward", ["plant.waist_height_m=0"], "plant.waist_height_m"),
    ("walk_forward", ["plant.leg_mass_kg=15"], "plant.leg_mass_kg"),
    ("walk_forward", ["plant.physics_dt_s=0.00001"], "plant.physics_dt_s"),
    ("walk_forward", ["plant.physics_dt_s=0.0001", "controller.control_dt_s=0.0002"],
     "controller.control_dt_s"),
]


def _id(case) -> str:
    name, overrides, key = case
    return f"{name}:{key}:{'|'.join(overrides)[:40]}"


def _stops_before_any_work(tmp_path: Path, monkeypatch, argv: list[str]):
    monkeypatch.chdir(tmp_path)
    before = sorted(tmp_path.rglob("*"))
    result = CliRunner().invoke(app, ["run", *argv, "--out", str(tmp_path / "runs")])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "runs").exists()
    assert sorted(tmp_path.rglob("*")) == before  # nothing written, MUJOCO_LOG.TXT neither
    return result


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_a_bad_config_stops_naming_file_and_key(case, tmp_path, monkeypatch):
    name, overrides, key = case
    path = EXPERIMENTS / f"{name}.toml"
    argv = [str(path)] + [word for o in overrides for word in ("--set", o)]
    result = _stops_before_any_work(tmp_path, monkeypatch, argv)
    assert str(path) in result.stderr
    assert re.search(rf"(^|\W){re.escape(key)}(\W|$)", result.stderr), result.stderr


#: Files that are no experiment at all, and what the message says.
FILES = [
    (b"", "name"),  # empty: no name, no scenario
    (b'name = "x"\n', "scenario"),
    (b'name = "x"\n[scenario]\nkind = "walk"\nn_steps = \n', "not valid TOML"),
    (b"\xff\xfe\x00binary", "not UTF-8"),
    ('name = "café"\n'.encode("latin-1"), "not UTF-8"),
    (None, "is a directory"),
]


@pytest.mark.parametrize("content, hint", FILES, ids=[h for _, h in FILES])
def test_a_file_that_is_no_experiment_stops_naming_it(content, hint, tmp_path, monkeypatch):
    path = tmp_path / "bad.toml"
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    result = _stops_before_any_work(tmp_path, monkeypatch, [str(path)])
    assert str(path) in result.stderr and hint in result.stderr


def test_validate_checks_every_file_and_lists_every_bad_one(tmp_path):
    (tmp_path / "dir.toml").mkdir()
    (tmp_path / "bin.toml").write_bytes(b"\xff\x00")
    result = CliRunner().invoke(app, ["validate", str(tmp_path / "dir.toml"),
                                      str(tmp_path / "bin.toml"),
                                      str(EXPERIMENTS / "tracking.toml")])
    assert result.exit_code == 2
    assert "dir.toml: is a directory" in result.stderr and "bin.toml: not UTF-8" in result.stderr
    assert "tracking.toml: ok" in result.stdout


@pytest.mark.parametrize("option", [["--jobs", "0"], ["--jobs", "-1"], ["--out", "FILE"],
                                    ["--executor", "slurm"]], ids=" ".join)
def test_bad_options_stop_before_any_work(option, tmp_path, monkeypatch):
    (tmp_path / "FILE").write_text("a file\n")
    monkeypatch.chdir(tmp_path)
    argv = [str(EXPERIMENTS / "tracking.toml"), *option]
    result = CliRunner().invoke(app, ["run", *argv])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert option[0] in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FILE"]


def test_the_readme_counts_these_cases():
    total = len(CASES) + len(FILES)
    assert total >= 60
    assert f"{total} malformed or extreme configs" in (ROOT / "README.md").read_text()
