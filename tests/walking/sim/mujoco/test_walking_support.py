"""The MuJoCo backend's additions for walking: target sequences, a chosen standing
pose, leg COMs in the observation (on COMAN)."""

import mujoco
import numpy as np
import pytest

from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, standing_pose
from walking.sim.mujoco.humanoid import MujocoHumanoid
from walking.sim.mujoco.model import add_stand_keyframe, build_spec, compile_model

COMAN = load_description()
KIN = kinematics(COMAN)


def stand_joint_angles():
    return standing_pose(KIN)


@pytest.fixture(scope="module")
def model():
    return compile_model()


def test_a_sequence_of_equal_targets_is_one_step(model):
    a, b = MujocoHumanoid(model), MujocoHumanoid(model)
    q = stand_joint_angles()
    a.reset(), b.reset()
    one = a.step(q, 0.02)
    many = b.step_targets(np.tile(q, (5, 1)), 0.02)
    np.testing.assert_array_equal(one.joint_positions, many.joint_positions)
    assert many.time == pytest.approx(0.02)


def test_targets_are_held_for_equal_slices(model):
    robot = MujocoHumanoid(model)
    robot.reset()
    q = stand_joint_angles()
    targets = np.tile(q, (4, 1))
    targets[-1, COMAN.joint_index["LElbj"]] -= 0.2
    robot.step_targets(targets, 0.02)
    np.testing.assert_array_equal(robot.targets, targets[-1])
    with pytest.raises(Exception, match="joint targets"):
        robot.step_targets(q, 0.02)


def test_observation_has_the_legs_coms(model):
    robot = MujocoHumanoid(model)
    obs = robot.reset()
    legs = [model.body(leg.link).id for leg in COMAN.legs]
    np.testing.assert_allclose(obs.true_leg_coms, robot.data.subtree_com[legs])
    assert obs.true_leg_coms[0, 1] > 0 > obs.true_leg_coms[1, 1]


def test_stand_keyframe_with_wider_feet_puts_the_soles_on_the_floor():
    spec = build_spec(COMAN)
    q = add_stand_keyframe(spec, COMAN, "wide", 0.46, 0.09)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("wide").id)
    mujoco.mj_forward(m, d)
    np.testing.assert_array_equal(d.act, q)
    for leg, sign in zip(COMAN.legs, (1, -1), strict=True):
        np.testing.assert_allclose(d.site(leg.sole_frame).xpos, [0.0, sign * 0.09, 0.0],
                                   atol=1e-12)
    assert d.body(COMAN.root).xpos[2] == pytest.approx(0.46)
