"""Experiment configs: every shipped file validates; every bad input names file and key."""

from pathlib import Path

import pytest

from harness.config.files import load_experiment
from harness.config.schema import ConfigError

EXPERIMENTS = sorted(Path(__file__).resolve().parents[3].glob("experiments/[!_]*.toml"))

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
        ('name = "t"\n[scenario]\nkind = "fly"\n', "scenario.kind",
         "unknown kind (got 'fly'); allowed: 'walk', 'path', 'disk', 'omni'"),
        ('name = "t"\n[scenario]\nn_steps = 3\n', "scenario.kind", "missing; allowed: 'walk'"),
        (MINIMAL + '[plant]\nkind = "robot"\n', "plant.kind",
         "unknown kind (got 'robot'); allowed: 'model', 'humanoid'"),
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


@pytest.mark.parametrize(
    "text, key, close, allowed",
    [
        (MINIMAL + "n_stepz = 3\n", "scenario.n_stepz", "'n_steps'", "step_length_m"),
        (MINIMAL + "[gait]\nswing_rize = 0.4\n", "gait.swing_rize", "'swing_rise'",
         "swing_fall"),
        ('name = "t"\nmodle = "lipm"\n[scenario]\nkind = "walk"\n', "modle", "'model'",
         "compare"),
        (MINIMAL + '[plant]\nkind = "humanoid"\n[plant.landing_compliance_settings]\n'
         "hold_z = 0.1\n", "plant.landing_compliance_settings.hold_z", "'hold_s'",
         "max_lift_wait_s"),
        (MINIMAL + "[scenario.push]\nforcen = 10.0\n", "scenario.push.forcen", "'force_n'",
         "duration_s"),
        (MINIMAL + "[[search]]\nmetric = 'm'\nkey = 'seed'\nhigh = 3\nzzz = 1\n",
         "search.0.zzz", None, "resolution"),
    ],
)
def test_an_unknown_key_names_the_closest_key_and_what_its_table_allows(
        tmp_path, text, key, close, allowed):
    with pytest.raises(ConfigError) as info:
        load_experiment(write(tmp_path, text))
    line = next(ln for ln in str(info.value).splitlines() if key + ": unknown key" in ln)
    assert ("did you mean " + close in line) if close else "did you mean" not in line
    assert "Allowed here:" in line and allowed in line


def test_an_extends_of_a_missing_file_names_the_closest_and_the_base_files(tmp_path):
    (tmp_path / "_robot.toml").write_text('[gait]\nswing_rise = 0.4\n')
    path = write(tmp_path, 'extends = "_robt.toml"\n' + MINIMAL)
    with pytest.raises(ConfigError) as info:
        load_experiment(path)
    assert str(info.value) == (f"{path}: extends: no file '_robt.toml' next to it; did you "
                               "mean '_robot.toml'? Base files there: _robot.toml.")
    (tmp_path / "_robot.toml").unlink()
    with pytest.raises(ConfigError, match=r"no file '_robt.toml' next to it\.$"):
        load_experiment(path)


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


def test_a_file_extends_a_base_and_overrides_it(tmp_path):
    (tmp_path / "_base.toml").write_text(
        'model = "lipm"\n[gait]\nsingle_support_s = 0.24\ndouble_support_s = 0.16\n')
    path = tmp_path / "exp.toml"
    path.write_text('extends = "_base.toml"\n' + MINIMAL + '[gait]\ndouble_support_s = 0.36\n')
    exp, data = load_experiment(path)
    assert exp.model == "lipm"  # from the base
    assert exp.gait.single_support_s == 0.24 and exp.gait.double_support_s == 0.36
    assert "extends" not in data


def test_an_error_in_a_base_names_the_base_that_set_the_key(tmp_path):
    (tmp_path / "_base.toml").write_text("[gait]\nsingle_support_s = -1.0\n")
    path = tmp_path / "exp.toml"
    path.write_text('extends = "_base.toml"\n' + MINIMAL)
    with pytest.raises(ConfigError) as error:
        load_experiment(path)
    text = str(error.value)
    assert str(path) in text and "gait.single_support_s" in text
    assert f"[set in {tmp_path / '_base.toml'}]" in text
    # an override takes the key back from the base: the error is the command line's
    with pytest.raises(ConfigError) as error:
        load_experiment(path, ["gait.single_support_s=-2.0"])
    assert "set in" not in str(error.value)


def test_extends_refuses_a_cycle_and_a_missing_or_odd_base(tmp_path):
    (tmp_path / "a.toml").write_text('extends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('extends = "a.toml"\n')
    with pytest.raises(ConfigError, match="comes back"):
        load_experiment(tmp_path / "a.toml")
    path = write(tmp_path, 'extends = "_missing.toml"\n' + MINIMAL)
    with pytest.raises(ConfigError, match="extends: no file '_missing.toml' next to it"):
        load_experiment(path)
    path = write(tmp_path, "extends = 3\n" + MINIMAL)
    with pytest.raises(ConfigError, match="extends"):
        load_experiment(path)


def test_a_table_in_a_sweep_merges_into_its_key():
    from harness.config.files import sweep_points, trial_data
    from harness.config.schema import Experiment

    path = Path(__file__).resolve().parents[3] / "experiments/terrain_ablation.toml"
    exp, data = load_experiment(path)
    variants = [p["plant"] for p in sweep_points(exp)]
    assert {} in variants and {"landing_compliance": False} in variants
    trial = Experiment.model_validate(trial_data(data, "lipm", {"plant": {"force_difference":
                                                                          False}}))
    assert trial.plant.kind == "humanoid" and trial.plant.force_difference is False
    assert trial.plant.landing_compliance is True  # the rest of the table stays
