"""When the simulated humanoid counts as fallen (``walking.sim.mujoco.falls``), on COMAN."""

import math

import mujoco
import numpy as np
import pytest

from walking.robot.description import load_description
from walking.sim.mujoco.falls import fallen
from walking.sim.mujoco.model import build_spec, compile_model
from walking.sim.mujoco.names import STAND_KEYFRAME

COMAN = load_description()


@pytest.fixture(scope="module")
def model():
    return compile_model()


def _standing(model) -> mujoco.MjData:
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(STAND_KEYFRAME).id)
    mujoco.mj_forward(model, d)
    return d


def _turned(model, axis, angle, height=None) -> mujoco.MjData:
    d = _standing(model)
    d.qpos[3:7] = np.r_[math.cos(angle / 2), math.sin(angle / 2) * np.eye(3)[axis]]
    if height is not None:
        d.qpos[2] = height
    mujoco.mj_forward(model, d)
    return d


def test_fall_criteria(model):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(STAND_KEYFRAME).id)
    mujoco.mj_forward(model, d)
    assert fallen(d, COMAN) is None
    assert fallen(d, COMAN, stand_height=1.0) == "waist_low"
    # Contacts of the soles alone do not count as a fall.
    mujoco.mj_step(model, d, nstep=20)
    mujoco.mj_forward(model, d)
    assert d.ncon > 0 and fallen(d, COMAN) is None
    a = math.radians(50.0)
    d.qpos[3:7] = [math.cos(a / 2), math.sin(a / 2), 0.0, 0.0]
    mujoco.mj_forward(model, d)
    assert fallen(d, COMAN) == "tilt"


@pytest.mark.parametrize("axis", [0, 1])
def test_a_robot_lying_on_the_floor_has_fallen(model, axis):
    assert fallen(_turned(model, axis, math.pi / 2, height=0.1), COMAN) == "waist_low"
    assert fallen(_turned(model, axis, -math.pi / 2, height=0.1), COMAN) == "waist_low"


def test_the_waist_height_limit_is_the_fraction_of_the_standing_height(model):
    d = _standing(model)
    limit = COMAN.stand_waist_height / COMAN.fall_height_fraction  # 0.48 m stands at it
    assert fallen(d, COMAN, stand_height=limit * (1 - 1e-6)) is None
    assert fallen(d, COMAN, stand_height=limit * (1 + 1e-6)) == "waist_low"


def test_height_counts_above_the_soles_so_terrain_does_not_matter(model):
    d = _standing(model)
    d.qpos[2] += 0.3  # standing on a 30 cm step (or in the air)
    mujoco.mj_forward(model, d)
    assert fallen(d, COMAN) is None
    d.qpos[2] -= 0.3 + 0.2  # the waist 28 cm above the floor, but 48 cm above the soles
    mujoco.mj_forward(model, d)
    assert fallen(d, COMAN) is None


@pytest.mark.parametrize("axis", [0, 1])
def test_the_tilt_limit_is_the_descriptions(model, axis):
    for sign in (1, -1):
        below = _turned(model, axis, sign * (COMAN.fall_tilt - 0.01))
        above = _turned(model, axis, sign * (COMAN.fall_tilt + 0.01))
        assert fallen(below, COMAN) is None
        assert fallen(above, COMAN) == "tilt"
    assert fallen(_turned(model, 2, 2.0), COMAN) is None  # turning is not tilting


def test_a_contact_of_any_robot_shape_but_a_sole_is_a_fall():
    spec = build_spec(COMAN)
    foot = next(g for g in spec.geoms if g.parent.name == "LFoot")
    foot.name, foot.conaffinity = "left_foot_shape", 1  # collides with the floor now
    model = spec.compile()
    d = _standing(model)
    assert fallen(d, COMAN) is None
    d.qpos[2] -= 0.1  # the ankle 1 cm into the floor: the foot's shape touches it
    mujoco.mj_forward(model, d)
    assert d.ncon > 0
    assert fallen(d, COMAN) == "contact:left_foot_shape"
