"""The description loader: COMAN's folder, and the errors a broken folder gives."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from walking.exceptions import ModelDefinitionError
from walking.robot.description import COMAN, description_digest, load_description


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    """A copy of COMAN's description to break."""
    return Path(shutil.copytree(COMAN, tmp_path / "robot"))


def edit(folder: Path, old: str, new: str, file: str = "robot.toml") -> None:
    path = folder / file
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


def test_coman_is_the_default_and_reads_its_figures():
    d = load_description()
    assert d.folder == COMAN.resolve() and d.name == "coman"
    assert len(d.actuated) == 23 and d.root == "Waist" and d.torso == "DWYTorso"
    assert [leg.side for leg in d.legs] == ["left", "right"]
    assert d.legs[0].joints == ("LHipSag", "LHipLat", "LHipYaw", "LKneeSag", "LAnkLat",
                                "LAnkSag")
    assert d.legs[1].link == "RHipMot" and d.legs[1].ft_frame == "r_leg_ft"
    assert d.stand_waist_height == 0.48 and dict(d.stand_joints)["RShLat"] == -0.15
    assert (d.leg_gains.kp, d.leg_gains.kv, d.upper_gains.kp) == (1000.0, 20.0, 500.0)
    assert d.torque_limit == 50.0 and d.armature == 0.02 and d.damping == 0.5
    assert d.friction == (1.0, 0.005, 0.0001) and d.sole_solref == (0.005, 1.0)
    assert d.fall_height_fraction == 0.6 and d.fall_tilt == pytest.approx(0.785398, abs=1e-6)
    assert (d.scale, d.leg_mass_scale) == (1.0, 1.0)
    # the legs' links: each leg's hip-pitch child and below (feet, soles, corners)
    assert {"LHipMot", "LFoot", "l_sole", "RFootmot"} <= d.leg_links
    assert "Waist" not in d.leg_links and "LShp" in d.arm_links


def test_a_copy_loads_the_same_and_is_read_again_when_edited(folder):
    copy = load_description(folder)
    assert copy.actuated == load_description().actuated
    assert load_description(folder) is copy  # cached while the files are unchanged
    digest = description_digest(folder)
    edit(folder, 'name = "coman"', 'name = "coman_copy"')
    assert load_description(folder).name == "coman_copy"
    assert description_digest(folder) != digest


@pytest.mark.parametrize(("old", "new", "message"), [
    ('root = "Waist"\n', "", r"robot\.toml: root: missing"),
    ('torso = "DWYTorso"', 'torso = "Chest"', r"torso: 'Chest' has no row in the links table"),
    ('"WaistLat", "WaistSag", "WaistYaw",\n', '"WaistLat", "WaistSag", "Neck",\n',
     r"actuated: 'Neck' is not in the joints table"),
    ('link = "LHipMot"', 'link = "LThighUpLeg"',
     r"legs\.left\.link: 'LThighUpLeg' is not the child of the hip pitch joint 'LHipSag'"),
    ('foot = "RFoot"', 'foot = "RFootmot"',
     r"legs\.right\.foot: 'RFootmot' is not the child of the ankle pitch joint"),
    ('ft_frame = "l_leg_ft"', 'ft_frame = "l_leg_fts"',
     r"legs\.left\.ft_frame: 'l_leg_fts' is no joint's child"),
    ('joints = ["LShSag", "LShLat", "LShYaw", "LElbj"]', 'joints = ["LShSag"]\nhand = 1',
     r"arms\.left\.hand: unknown key"),
    ("[legs.right]", "[legs.middle]", r"legs\.middle: unknown leg"),
    ("leg = 0.05", "leg = -0.05", r"gains\.saturation_error_rad\.leg: must be positive"),
    ("torque_limit_nm = 50.0", 'torque_limit_nm = "50"',
     r"gains\.torque_limit_nm: must be a finite number, got '50'"),
    ("condim = 3", "condim = 2", r"contact\.condim: must be 1, 3, 4 or 6"),
    ("friction = [1.0, 0.005, 0.0001]", "friction = [1.0, 0.005]",
     r"contact\.friction: must be a list of 3 finite numbers"),
    ("waist_height_fraction = 0.6", "waist_height_fraction = 1.5",
     r"fall\.waist_height_fraction: must be at most 1"),
    ("LElbj = -0.4", "LKneeSag = -0.4",
     r"stand\.joints\.LKneeSag: must be an actuated joint outside the legs"),
    ("[ft]\n", "[ft]\nthreshold = 3\n", r"ft\.threshold: unknown key"),
    ('name = "coman"', 'name = "coman"\nname2 = "x"', r"name2: unknown key"),
    ('name = "coman"', 'name = "coman"\nnmae = "x"',
     r"nmae: unknown key; did you mean 'name'\? Allowed here: actuated, arms, .*torso"),
    ('name = "coman"', 'name = "coman', r"robot\.toml: not valid TOML"),
])
def test_a_broken_description_names_the_file_and_the_key(folder, old, new, message):
    edit(folder, old, new)
    with pytest.raises(ModelDefinitionError, match=message) as error:
        load_description(folder)
    assert str(folder / "robot.toml") in str(error.value)


def test_a_missing_folder_or_file_says_what_a_description_is(tmp_path):
    with pytest.raises(ModelDefinitionError, match="not a folder .* robot.toml"):
        load_description(tmp_path / "nowhere")
    with pytest.raises(ModelDefinitionError, match=r"robot\.toml: no such file"):
        load_description(tmp_path)


def test_the_robot_package_imports_no_mujoco():
    """walking/robot is numpy and the standard library only (any backend can use it)."""
    code = ("import sys, pkgutil, importlib, walking.robot as r\n"
            "for m in pkgutil.iter_modules(r.__path__): importlib.import_module("
            "'walking.robot.' + m.name)\n"
            "print('mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
