"""Figures of the compiled robot and its three-mass model (``walking.sim.mujoco.summary``)."""

import mujoco
import numpy as np
import pytest

from walking.robot.description import load_description
from walking.sim.mujoco.model import add_stand_keyframe, build_spec, compile_model
from walking.sim.mujoco.summary import robot_summary, three_mass_model

COMAN = load_description()


@pytest.fixture(scope="module")
def model():
    return compile_model()


@pytest.fixture(scope="module")
def summary(model):
    return robot_summary(model, COMAN)


def test_robot_summary_and_three_mass_parameters(model):
    s = robot_summary(model, COMAN)
    tm = s["three_mass"]
    assert s["total_mass"] == pytest.approx(31.4639, abs=1e-3)
    assert s["n_actuated"] == 23
    assert s["waist_height"] == pytest.approx(0.48)
    assert s["foot_length"] == pytest.approx(0.2)
    assert s["foot_width"] == pytest.approx(0.1)
    assert 0.85 < s["standing_height"] < 0.97
    legs_and_torso = tm["m_stance"] + tm["m_swing"] + tm["m_torso"]
    assert legs_and_torso == pytest.approx(s["total_mass"])
    masses = np.array([tm["m_stance"], tm["m_torso"], tm["m_swing"]])
    heights = np.array([tm["z_stance"], tm["z_torso"], tm["z_swing"]])
    assert masses @ heights / masses.sum() == pytest.approx(tm["z_com"], abs=1e-12)
    assert tm["z_com"] == pytest.approx(s["com_height"])
    # The prototype's figures (humanoid-notes.md).
    assert tm["m_stance"] == pytest.approx(6.42, abs=0.01)
    assert tm["m_torso"] == pytest.approx(18.62, abs=0.01)
    assert tm["z_stance"] == pytest.approx(0.274, abs=0.003)
    assert tm["z_torso"] == pytest.approx(0.670, abs=0.003)
    assert tm["z_com"] == pytest.approx(0.509, abs=0.001)
    np.testing.assert_allclose(s["com_offset_from_waist"], [0.019, 0, 0.029],
                               atol=0.001)
    for offset in tm["leg_com_offsets"]:
        assert offset[0] == pytest.approx(0.034, abs=0.001)
        assert abs(offset[1]) < 0.002
    np.testing.assert_allclose(tm["torso_com_offset"], [0.009, 0.0, 0.19], atol=0.001)
    model3 = three_mass_model(model, COMAN)
    assert model3.total_mass == pytest.approx(s["total_mass"])
    assert model3.z_torso == tm["z_torso"]


def test_the_masses_are_the_link_tables(summary):
    links = COMAN.links
    assert summary["total_mass"] == pytest.approx(sum(link.mass for link in links.values()),
                                                  rel=1e-14)
    legs = sum(links[name].mass for name in COMAN.leg_links if name in links)
    assert sum(summary["leg_masses"]) == pytest.approx(legs, rel=1e-14)
    assert summary["leg_masses"][0] == pytest.approx(summary["leg_masses"][1], rel=1e-12)
    assert summary["torso_mass"] == pytest.approx(summary["total_mass"] - legs, rel=1e-14)


def test_the_three_mass_parameters_are_the_summarys(summary):
    tm = summary["three_mass"]
    assert (tm["m_stance"], tm["m_swing"]) == tuple(summary["leg_masses"])
    assert tm["m_torso"] == summary["torso_mass"]
    assert tm["z_stance"] == pytest.approx(tm["z_swing"], abs=1e-6)  # a symmetric stance
    assert 0.0 < tm["z_stance"] < summary["waist_height"] < tm["z_torso"]
    assert 0.0 < summary["com_height"] < summary["standing_height"]
    # The torso's COM is the whole COM with the legs taken out.
    com_z = summary["com_offset_from_waist"][2]
    legs = np.array(summary["leg_masses"]) @ [tm["z_stance"], tm["z_swing"]]
    torso_z = (summary["total_mass"] * summary["com_height"] - legs) / summary["torso_mass"]
    assert torso_z == pytest.approx(tm["z_torso"], abs=1e-12)
    assert tm["torso_com_offset"][2] == pytest.approx(
        tm["z_torso"] - summary["waist_height"], abs=1e-12)
    assert com_z == pytest.approx(summary["com_height"] - summary["waist_height"], abs=1e-12)


def test_three_mass_model_is_built_from_the_summary(model, summary):
    tm, m3 = summary["three_mass"], three_mass_model(model, COMAN)
    assert (m3.m_stance, m3.m_torso, m3.m_swing) == (tm["m_stance"], tm["m_torso"],
                                                     tm["m_swing"])
    assert (m3.z_stance, m3.z_torso, m3.z_swing) == (tm["z_stance"], tm["z_torso"],
                                                     tm["z_swing"])
    assert m3.total_mass == pytest.approx(summary["total_mass"], rel=1e-14)


def test_the_com_is_mujocos_whole_body_com(model, summary):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("stand").id)
    mujoco.mj_forward(model, d)
    com = (model.body_mass[:, None] * d.xipos).sum(axis=0) / model.body_mass.sum()
    sole = min(d.site(leg.sole_frame).xpos[2] for leg in COMAN.legs)
    assert summary["com_height"] == pytest.approx(com[2] - sole, abs=1e-12)
    np.testing.assert_allclose(summary["com_offset_from_waist"],
                               com - d.body(COMAN.root).xpos, atol=1e-12)


def test_another_keyframe_gives_that_poses_figures(summary):
    spec = build_spec(COMAN)
    add_stand_keyframe(spec, COMAN, "crouch", waist_height=0.44)
    model = spec.compile()
    low = robot_summary(model, COMAN, keyframe="crouch")
    assert low["waist_height"] == pytest.approx(0.44, abs=1e-9)
    assert low["total_mass"] == summary["total_mass"]
    assert low["leg_masses"] == summary["leg_masses"]
    assert low["com_height"] < summary["com_height"] - 0.03
    assert low["standing_height"] < summary["standing_height"] - 0.03
    assert three_mass_model(model, COMAN, "crouch").z_torso == low["three_mass"]["z_torso"]
