"""The COMAN backend's additions for walking: target sequences, a chosen standing
pose, leg COMs in the observation, and the static-torque feedforward."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from walking.sim.coman import constants as C  # noqa: E402
from walking.sim.coman.humanoid import ComanHumanoid  # noqa: E402
from walking.sim.coman.model import (  # noqa: E402
    add_stand_keyframe,
    build_coman,
    compile_coman,
    stand_joint_angles,
)
from walking.sim.coman.sensors import foot_cop  # noqa: E402
from walking.sim.coman.statics import StaticTorques  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return compile_coman()


def test_a_sequence_of_equal_targets_is_one_step(model):
    a, b = ComanHumanoid(model), ComanHumanoid(model)
    q = stand_joint_angles()
    a.reset(), b.reset()
    one = a.step(q, 0.02)
    many = b.step_targets(np.tile(q, (5, 1)), 0.02)
    np.testing.assert_array_equal(one.joint_positions, many.joint_positions)
    assert many.time == pytest.approx(0.02)


def test_targets_are_held_for_equal_slices(model):
    robot = ComanHumanoid(model)
    robot.reset()
    q = stand_joint_angles()
    targets = np.tile(q, (4, 1))
    targets[-1, C.JOINT_INDEX["LElbj"]] -= 0.2
    robot.step_targets(targets, 0.02)
    np.testing.assert_array_equal(robot.data.ctrl, targets[-1])
    with pytest.raises(Exception, match="joint targets"):
        robot.step_targets(q, 0.02)


def test_observation_has_the_legs_coms(model):
    robot = ComanHumanoid(model)
    obs = robot.reset()
    legs = [model.body(C.HIP_PITCH_LINKS[s]).id for s in C.FEET]
    np.testing.assert_allclose(obs.true_leg_coms, robot.data.subtree_com[legs])
    assert obs.true_leg_coms[0, 1] > 0 > obs.true_leg_coms[1, 1]


def test_stand_keyframe_with_wider_feet_puts_the_soles_on_the_floor():
    spec = build_coman()
    q = add_stand_keyframe(spec, "wide", 0.46, 0.09)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("wide").id)
    mujoco.mj_forward(m, d)
    np.testing.assert_array_equal(d.ctrl, q)
    for s, sign in zip(C.FEET, (1, -1), strict=True):
        np.testing.assert_allclose(d.site(C.SOLE_SITES[s]).xpos, [0.0, sign * 0.09, 0.0],
                                   atol=1e-12)
    assert d.body(C.ROOT_BODY).xpos[2] == pytest.approx(0.46)


def test_static_torques_are_what_the_actuators_hold_at_rest(model):
    """The torques of vertical foot reactions at the measured centres of pressure
    (horizontal reactions, absent here, are not modelled)."""
    robot = ComanHumanoid(model)
    robot.reset()
    q = stand_joint_angles()  # symmetric: the feet push on the floor, not on each other
    for _ in range(300):
        obs = robot.step(q, 0.01)
    statics = StaticTorques(model)
    loads = -obs.ankle_forces[:, 2]
    cops = np.array([obs.true_ft_positions[i] + obs.true_ft_rotations[i]
                     @ foot_cop(obs.ankle_forces[i], obs.ankle_torques[i]) for i in range(2)])
    tau = statics.torques(obs.true_waist_position, obs.true_waist_quat, obs.joint_positions,
                          loads, cops)
    np.testing.assert_allclose(tau, robot.data.actuator_force, atol=0.05)
    assert statics.weight == pytest.approx(loads.sum(), rel=1e-3)
    offsets = statics.target_offsets(obs.true_waist_position, obs.true_waist_quat,
                                     obs.joint_positions, loads, cops)
    np.testing.assert_allclose(offsets * model.actuator_gainprm[:, 0], tau)
