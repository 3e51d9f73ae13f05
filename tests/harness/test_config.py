"""Experiment configs: every shipped file validates; every bad input names file and key."""

from pathlib import Path

import pytest

from harness.config import ConfigError, load_experiment

EXPERIMENTS = sorted(Path(__file__).resolve().parents[2].glob("experiments/*.toml"))

MINIMAL = 'name = "t"\n[scenario]\nkind = "walk"\n'


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "exp.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.name)
def test_every_experiment_validates(path):
    exp, _ = load_experiment(path)
    assert exp.name == path.stem


def test_experiment_files_exist():
    names = {p.stem for p in EXPERIMENTS}
    assert {"tracking", "noise", "disturbance", "path"} <= names


@pytest.mark.parametrize(
    "text, key, hint",
    [
        (MINIMAL + "n_stepz = 3\n", "scenario.n_stepz", "unknown key"),
        (MINIMAL + "[controller]\nhorizon = 'long'\n", "controller.horizon", "integer"),
        (MINIMAL + "[gait]\nzmp_scale = 1.5\n", "gait.zmp_scale", "less than or equal to 1"),
        (MINIMAL + "[controller]\nhorizon = 10\ncontrol_moves = 20\n", "controller",
         "must not exceed"),
        (MINIMAL + "[controller]\nsolver = 'nosuch'\n", "controller", "available"),
        (MINIMAL + "[plant]\nphysics_dt_s = 0.003\n", "(top level)",
         "multiple of plant.physics_dt_s"),
        ('name = "t"\nmodel = "cart"\n[scenario]\nkind = "walk"\n', "model", "three_mass"),
        ('name = "t"\n[scenario]\nkind = "fly"\n', "scenario", "walk"),
    ],
)
def test_bad_values_name_file_key_and_allowed(tmp_path, text, key, hint):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_experiment(path)
    message = str(info.value)
    assert str(path) in message
    assert key in message
    assert hint in message


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_experiment(tmp_path / "absent.toml")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_experiment(write(tmp_path, "name = \n"))


def test_overrides_are_typed_and_validated(tmp_path):
    path = write(tmp_path, MINIMAL)
    exp, _ = load_experiment(
        path, ["model=lipm", "gait.single_support_s=0.8", "controller.soft_zmp=false"])
    assert exp.model == "lipm"
    assert exp.gait.single_support_s == 0.8
    assert exp.controller.soft_zmp is False
    with pytest.raises(ConfigError, match=r"gait\.nope"):
        load_experiment(path, ["gait.nope=1"])
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        load_experiment(path, ["model"])
    with pytest.raises(ConfigError, match="--set"):
        load_experiment(path, ["controller.horizon=-3"])


def test_plant_union_errors_name_the_plain_key(tmp_path):
    path = write(tmp_path, MINIMAL + "[plant]\nnoise_std_m = -1\n")
    with pytest.raises(ConfigError, match=r"  plant\.noise_std_m: "):
        load_experiment(path)
