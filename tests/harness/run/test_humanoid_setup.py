"""The humanoid harness without long simulations: config, footsteps, setup, CLI."""

import json
from pathlib import Path

import numpy as np
import pytest
import typer
from matplotlib.image import imread
from typer.testing import CliRunner

from harness.cli import humanoid as humanoid_cli
from harness.config.files import load_experiment
from harness.config.schema import ConfigError
from harness.run.humanoid_setup import build_setup, humanoid_footsteps
from walking.models import BoundThreeMass, LipmModel
from walking.planning.footsteps import Side

ROOT = Path(__file__).resolve().parents[3]


def experiment(name: str, *overrides: str):
    return load_experiment(ROOT / "experiments" / f"{name}.toml", list(overrides))[0]


def test_every_model_is_calibrated_on_the_compiled_robot_by_one_rule():
    """Each model's masses are the built robot's parts at their centres of mass: the
    LIPM's one mass is the whole robot, at its COM's height and offset from the
    waist; the three-mass models' are the legs and the torso."""
    three = build_setup(experiment("walk_forward"))
    prescribed = build_setup(experiment("walk_forward", "model=three_mass_prescribed"))
    lipm = build_setup(experiment("walk_forward", "model=lipm"))
    assert isinstance(three.controller, BoundThreeMass) and three.decide_landing
    assert isinstance(prescribed.controller, BoundThreeMass)
    assert not prescribed.decide_landing
    assert isinstance(lipm.controller, LipmModel) and not lipm.decide_landing
    s = three.summary
    binding = three.controller.binding
    assert binding.torso_mass == pytest.approx(s["torso_mass"])
    assert binding.torso_height == pytest.approx(s["three_mass"]["z_torso"])
    np.testing.assert_allclose(binding.leg_masses, s["leg_masses"])
    assert lipm.controller.com_height == pytest.approx(s["com_height"])
    assert lipm.controller.mass == pytest.approx(s["total_mass"])
    assert three.plan.omega == pytest.approx(np.sqrt(9.81 / s["com_height"]))
    np.testing.assert_allclose(three.mass_map.torso_offset,
                               s["three_mass"]["torso_com_offset"][:2])
    np.testing.assert_allclose(lipm.mass_map.torso_offset, s["com_offset_from_waist"][:2])
    # one rule: the COM is the mass-weighted mean of the parts, in the standing pose
    parts = three.controller.masses @ three.controller.heights / three.controller.masses.sum()
    assert lipm.controller.com_height == pytest.approx(parts, abs=1e-9)
    assert lipm.mass_map.torso_offset[0] == pytest.approx(0.0194, abs=5e-4)


def test_footsteps_are_sole_centres_from_the_standing_pose():
    exp = experiment("walk_forward", "scenario.n_steps=3")
    setup = build_setup(exp)
    steps = setup.plan.footsteps
    assert [(f.x, f.y) for f in steps[:2]] == [(0.03, 0.0726), (0.03, -0.0726)]
    assert steps[-1].x == pytest.approx(0.33)


def test_turning_and_lateral_walks_use_commands_and_close_the_feet():
    turn = experiment("walk_turn", "scenario.n_steps=4")
    steps = humanoid_footsteps(turn, build_setup(turn).geometry)
    assert len(steps) == 2 + 4 + 1
    assert steps[-2].yaw == pytest.approx(0.2) and steps[-1].yaw == pytest.approx(0.2)
    side = experiment("walk_lateral", "scenario.n_steps=4")
    steps = humanoid_footsteps(side, build_setup(side).geometry)
    assert steps[2].side is Side.LEFT  # stepping out first
    assert np.mean([f.y for f in steps[-2:]]) == pytest.approx(4 * 0.03)


def test_a_plan_sole_larger_than_the_robots_is_refused():
    with pytest.raises(ConfigError, match=r"gait\.foot_length_m: larger than the robot's sole "
                                          r"\(coman: 0\.200 x 0\.100 m\)"):
        experiment("walk_forward", "gait.foot_length_m=0.3")
    exp = experiment("walk_forward")
    with pytest.raises(ValueError, match="exceed the robot's sole"):
        build_setup(exp.model_copy(update={"gait": exp.gait.model_copy(
            update={"foot_length_m": 0.3})}))


def test_robot_png_is_a_valid_png_where_offscreen_gl_works(tmp_path):
    if humanoid_cli.render_png(tmp_path / "coman.png") is None:
        pytest.skip("no offscreen OpenGL (EGL or OSMesa) here")
    image = imread(tmp_path / "coman.png")
    assert image.shape[:2] == humanoid_cli.PNG_SIZE and image.std() > 0


def _app() -> typer.Typer:
    app = typer.Typer()
    app.command()(humanoid_cli.robot)
    app.command()(humanoid_cli.view)
    return app


def test_robot_prints_the_summary_and_writes_the_mjcf(tmp_path):
    result = CliRunner().invoke(_app(), ["robot", "--xml", str(tmp_path / "coman.xml")])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout[: result.stdout.rindex("}") + 1])
    assert summary["total_mass"] == pytest.approx(31.46, abs=0.01)
    assert "<mujoco" in (tmp_path / "coman.xml").read_text()


def test_robot_png_renders_or_says_why_not(tmp_path, monkeypatch):
    monkeypatch.setattr(humanoid_cli, "render_png", lambda png, xml=None: None)
    result = CliRunner().invoke(_app(), ["robot", "--png", str(tmp_path / "a.png")])
    assert result.exit_code == 1
    assert "no offscreen OpenGL" in result.output


def test_view_without_a_display_says_so(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(humanoid_cli.sys, "platform", "linux")
    result = CliRunner().invoke(_app(), ["view", str(ROOT / "experiments/walk_forward.toml")])
    assert result.exit_code == 1
    assert "no display" in result.output
    result = CliRunner().invoke(_app(), ["view", str(ROOT / "experiments/tracking.toml")])
    assert result.exit_code == 2



def test_the_stabilizers_figures_scale_with_the_robot_by_their_dimensions():
    from harness.run.humanoid_setup import foot_stabilizer_settings, terrain_settings

    coman = experiment("walk_forward")
    twice = experiment("walk_forward", "robot.scale=2.0",
                       "plant.force_difference_settings.gain_mpns=1e-4")
    base = foot_stabilizer_settings(coman.model_copy(update={"plant": coman.plant.model_copy(
        update={"force_difference_settings": twice.plant.force_difference_settings})}),
        None, 0.02)
    big = foot_stabilizer_settings(twice, None, 0.02)
    assert big.ankle.contact_n == 8 * base.ankle.contact_n  # a force: with the weight
    assert big.ankle.damping_nms == 16 * base.ankle.damping_nms  # torque per joint rate
    assert big.ankle.leak_s == base.ankle.leak_s  # the gait's timing does not scale
    assert big.landing.contact_n == 8 * base.landing.contact_n
    assert big.landing.hold_s == base.landing.hold_s
    assert big.force_difference.max_m == 2 * base.force_difference.max_m
    assert terrain_settings(twice).search_depth_m == 2 * terrain_settings(coman).search_depth_m
    assert terrain_settings(coman) == type(terrain_settings(coman))()  # COMAN's own
