"""The MuJoCo model built from a description: COMAN's is the one built before the
robot became data, and scaling moves masses and inertias as the rule says.

The reference figures below were read once from the model the COMAN-specific
builder (``walking.sim.coman.model.build_coman``, removed) compiled; that
builder's ``spec.to_xml()`` was also identical, character for character, to
``build_spec().to_xml()``, and every numeric array of the two ``MjModel``s equal.
"""

import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.robot.description import COMAN, load_description
from walking.robot.scaling import scaled
from walking.sim.mujoco.model import build_spec, compile_model

BODIES = ["world", "Waist", "imu_link", "LHipMot", "LThighUpLeg", "LThighLowLeg", "LLowLeg",
          "LFootmot", "LFoot", "l_sole_plate", "RHipMot", "RThighUpLeg", "RThighLowLeg",
          "RLowLeg", "RFootmot", "RFoot", "r_sole_plate", "DWL", "DWS", "DWYTorso", "LShp",
          "LShr", "LShy", "LElb", "LForearm", "LWrMot2", "LWrMot3", "LSoftHand", "RShp",
          "RShr", "RShy", "RElb", "RForearm", "RWrMot2", "RWrMot3", "RSoftHand"]
SITES = ["imu", "l_ankle", "l_sole", "l_toe", "l_foot_upper_right_link",
         "l_foot_upper_left_link", "l_foot_lower_right_link", "l_foot_lower_left_link",
         "l_leg_ft", "r_ankle", "r_sole", "r_toe", "r_foot_upper_right_link",
         "r_foot_upper_left_link", "r_foot_lower_right_link", "r_foot_lower_left_link",
         "r_leg_ft", "torso", "gaze", "l_arm_ft", "l_wrist", "r_arm_ft", "r_wrist"]
STAND_QPOS = [0.0, 0.0, 0.48, 1.0, 0.0, 0.0, 0.0,
              -0.393184241383818, 0.0, 0.0, 0.8381240798108873, 0.0, -0.44493983842706974,
              -0.393184241383818, 0.0, 0.0, 0.8381240798108873, 0.0, -0.44493983842706974,
              0.0, 0.0, 0.0, 0.0, 0.15, 0.0, -0.4, 0.0, -0.15, 0.0, -0.4]


@pytest.fixture(scope="module")
def model():
    return compile_model()


def _names(model, kind: str, n: int) -> list[str]:
    return [getattr(model, kind)(i).name for i in range(n)]


def test_comans_model_is_the_one_built_before_it_became_data(model):
    m = model
    assert (m.nbody, m.njnt, m.ngeom, m.nsite, m.nsensor, m.nu, m.nkey) == (
        36, 24, 31, 23, 53, 46, 1)
    assert _names(m, "body", m.nbody) == BODIES
    assert _names(m, "site", m.nsite) == SITES
    sensors = _names(m, "sensor", m.nsensor)
    assert sensors[:4] == ["LHipSag_pos", "LHipSag_vel", "LHipLat_pos", "LHipLat_vel"]
    assert sensors[-7:] == ["imu_quat", "imu_gyro", "imu_acc", "l_ankle_force",
                            "l_ankle_torque", "r_ankle_force", "r_ankle_torque"]
    assert m.body_subtreemass[1] == pytest.approx(31.46386019600001, rel=1e-15)
    assert m.body_mass.sum() == pytest.approx(31.463860196, rel=1e-15)
    assert m.body_inertia.sum() == pytest.approx(0.19689265333, rel=1e-12)
    assert m.body_pos.sum() == pytest.approx(-0.9553940440000002, rel=1e-12)
    assert np.abs(m.body_ipos).sum() == pytest.approx(1.3953659114432, rel=1e-12)
    assert m.jnt_range.sum() == pytest.approx(-6.457800000000001, rel=1e-12)
    assert m.actuator_gainprm[:23, 0].sum() == 17500.0  # the servos
    assert m.actuator_biasprm[:23, 2].sum() == pytest.approx(-350.0, rel=1e-12)
    assert m.actuator_gainprm[23:, 0].sum() == 23.0  # the feed-forward motors
    np.testing.assert_allclose(m.key_qpos[0], STAND_QPOS, atol=1e-15)
    assert build_spec().modelname == "coman"


def test_scale_moves_mass_as_the_cube_and_inertia_as_the_fifth_power(model):
    s = 1.25
    big = compile_model(scaled(load_description(), s))
    assert big.body_subtreemass[1] == pytest.approx(31.46386019600001 * s**3, rel=1e-12)
    assert big.body_subtreemass[1] == pytest.approx(61.45, abs=0.01)
    np.testing.assert_allclose(big.body_mass, model.body_mass * s**3, rtol=1e-12)
    np.testing.assert_allclose(big.body_inertia, model.body_inertia * s**5, rtol=1e-9)
    np.testing.assert_allclose(big.body_pos, model.body_pos * s, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(big.jnt_range, model.jnt_range)
    np.testing.assert_allclose(big.actuator_gainprm[:23, 0],
                               model.actuator_gainprm[:23, 0] * s**4)
    np.testing.assert_allclose(big.jnt_actfrcrange, model.jnt_actfrcrange * s**4)
    np.testing.assert_allclose(big.geom_size[big.geom("l_sole_box").id],
                               model.geom_size[model.geom("l_sole_box").id] * s)
    np.testing.assert_allclose(big.key_qpos[0, 7:], model.key_qpos[0, 7:], atol=1e-12)
    assert big.key_qpos[0, 2] == pytest.approx(0.48 * s)


def test_leg_mass_scale_makes_the_legs_heavier_and_nothing_else(model):
    heavy = compile_model(scaled(load_description(), leg_mass_scale=1.5))
    for body in ("LHipMot", "RHipMot"):
        assert heavy.body_subtreemass[heavy.body(body).id] == pytest.approx(
            1.5 * model.body_subtreemass[model.body(body).id], rel=1e-12)
    torso = model.body("DWL").id
    assert heavy.body_subtreemass[torso] == model.body_subtreemass[torso]
    np.testing.assert_array_equal(heavy.actuator_gainprm, model.actuator_gainprm)
    np.testing.assert_array_equal(heavy.body_pos, model.body_pos)


def test_actuated_joints_out_of_the_trees_order_are_refused(tmp_path: Path):
    folder = Path(shutil.copytree(COMAN, tmp_path / "robot"))
    toml = folder / "robot.toml"
    text = toml.read_text()
    waist = '  "WaistLat", "WaistSag", "WaistYaw",\n'
    assert waist in text
    text = text.replace(waist, "").replace("actuated = [\n", "actuated = [\n" + waist)
    toml.write_text(text)
    with pytest.raises(ModelDefinitionError, match="in the order the tree puts them"):
        compile_model(load_description(folder))


def test_the_sole_plates_carry_the_soles_and_the_ft_sites(model):
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    for leg in load_description().legs:
        plate = model.body(leg.sole_plate).id
        assert model.body_mass[plate] == 0.0
        assert model.geom_bodyid[model.geom(leg.sole_geom).id] == plate
        assert model.site_bodyid[model.site(leg.ft_frame).id] == plate
