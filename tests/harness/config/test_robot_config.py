"""The [robot] section: which description, at what scale; the defaults it gives the
gait; where a relative description lives; what the trial key sees; tmh robot."""

import json
import shutil
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from harness.cli import humanoid as humanoid_cli
from harness.config.files import load_experiment
from harness.config.schema import ConfigError, RobotConfig
from harness.run.store import trial_key
from walking.robot.description import COMAN

ROOT = Path(__file__).resolve().parents[3]
WALK = ROOT / "experiments" / "walk_forward.toml"


def test_without_a_robot_section_the_config_is_what_it_was():
    exp, _ = load_experiment(WALK)
    assert exp.robot == RobotConfig()
    dumped = exp.model_dump(mode="json")
    assert "robot" not in dumped  # hashes and resolved.json as before the section
    g = dumped["gait"]  # the robot's own feet, exactly the figures _coman.toml had
    assert (g["half_width_m"], g["foot_length_m"], g["foot_width_m"]) == (0.0726, 0.2, 0.1)
    same, _ = load_experiment(WALK, ["robot.scale=1.0"])  # the default, said aloud
    assert trial_key(same) == trial_key(exp)


def test_a_scaled_robot_brings_its_own_feet_unless_the_file_sets_them():
    exp, _ = load_experiment(WALK, ["robot.scale=1.25"])
    assert exp.gait.half_width_m == pytest.approx(0.0726 * 1.25)
    assert (exp.gait.foot_length_m, exp.gait.foot_width_m) == pytest.approx((0.25, 0.125))
    assert exp.model_dump(mode="json")["robot"]["scale"] == 1.25
    small, _ = load_experiment(WALK, ["robot.scale=0.8", "gait.foot_length_m=0.1"])
    assert small.gait.foot_length_m == 0.1
    assert small.gait.foot_width_m == pytest.approx(0.08)
    with pytest.raises(ConfigError, match=r"gait\.foot_length_m: larger than the robot's sole "
                                          r"\(coman: 0\.160 x 0\.080 m\)"):
        load_experiment(WALK, ["robot.scale=0.8", "gait.foot_length_m=0.2"])


def test_the_model_plant_has_no_robot_section():
    with pytest.raises(ConfigError, match="robot: the \\[robot\\] section describes the "
                                          "humanoid's robot"):
        load_experiment(ROOT / "experiments" / "tracking.toml", ["robot.scale=2.0"])


@pytest.mark.parametrize(("override", "message"), [
    ("robot.scale=0", "robot.scale: Input should be greater than 0"),
    ("robot.scale=\"big\"", "robot.scale: must be a number, not text"),
    ("robot.mass=3", "robot.mass: unknown key"),
    ("robot.description=\"nowhere\"", "nowhere: not a folder"),
])
def test_bad_robot_values_name_the_key(override, message):
    with pytest.raises(ConfigError, match=message.replace(".", r"\.").replace("[", r"\[")):
        load_experiment(WALK, [override])


def test_a_relative_description_is_relative_to_the_file_that_sets_it(tmp_path, monkeypatch):
    shutil.copytree(COMAN, tmp_path / "robots" / "mine")
    for name in ("walk_forward.toml", "_coman.toml"):
        shutil.copy(ROOT / "experiments" / name, tmp_path / name)
    with open(tmp_path / "walk_forward.toml", "a") as f:
        f.write('\n[robot]\ndescription = "robots/mine"\n')
    monkeypatch.chdir(ROOT)
    exp, _ = load_experiment(tmp_path / "walk_forward.toml")
    assert Path(exp.robot.description) == (tmp_path / "robots" / "mine").resolve()
    monkeypatch.chdir(tmp_path / "robots")  # on the command line: the current directory
    exp, _ = load_experiment(WALK, ["robot.description=\"mine\""])
    assert Path(exp.robot.description) == (tmp_path / "robots" / "mine").resolve()


def test_the_trial_key_follows_the_description_files(tmp_path):
    folder = Path(shutil.copytree(COMAN, tmp_path / "mine"))
    exp, _ = load_experiment(WALK, [f"robot.description=\"{folder}\""])
    before = trial_key(exp)
    toml = folder / "robot.toml"
    toml.write_text(toml.read_text().replace("leg = 0.05", "leg = 0.045"))
    assert trial_key(exp) != before


def _app() -> typer.Typer:
    app = typer.Typer()
    app.command()(humanoid_cli.robot)
    app.command()(humanoid_cli.view)
    return app


def _summary(output: str) -> dict:
    return json.loads(output[: output.rindex("}") + 1])


def test_tmh_robot_shows_the_robot_an_experiment_builds():
    runner = CliRunner()
    plain = _summary(runner.invoke(_app(), ["robot"]).stdout)
    assert plain["robot"] == {"name": "coman", "description": str(COMAN.resolve()),
                              "scale": 1.0, "leg_mass_scale": 1.0}
    assert plain["total_mass"] == pytest.approx(31.46, abs=0.01)
    result = runner.invoke(_app(), ["robot", str(WALK), "--set", "robot.scale=1.25"])
    assert result.exit_code == 0, result.output
    big = _summary(result.stdout)
    assert big["total_mass"] == pytest.approx(plain["total_mass"] * 1.25**3, rel=1e-12)
    assert big["total_mass"] == pytest.approx(61.45, abs=0.005)
    assert big["waist_height"] == pytest.approx(0.48 * 1.25)
    assert big["foot_length"] == pytest.approx(0.25)
    alone = _summary(runner.invoke(_app(), ["robot", "--set", "robot.leg_mass_scale=1.5"]).stdout)
    assert alone["leg_masses"] == pytest.approx([1.5 * m for m in plain["leg_masses"]])
    assert alone["torso_mass"] == pytest.approx(plain["torso_mass"])
    wrong = runner.invoke(_app(), ["robot", "--set", "gait.half_width_m=0.1"])
    assert wrong.exit_code == 2 and "only robot.KEY" in wrong.output
    model_plant = runner.invoke(_app(), ["robot", str(ROOT / "experiments" / "tracking.toml")])
    assert model_plant.exit_code == 2
