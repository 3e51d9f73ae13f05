"""The torque-level joint control inside MuJoCo: ramped impedance targets, feed-forward
motors, the torque limit at the joint, run-time stiffness (walking.sim.mujoco)."""

import mujoco
import numpy as np
import pytest

from walking.exceptions import StateError
from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, standing_pose
from walking.sim.mujoco.humanoid import MujocoHumanoid
from walking.sim.mujoco.model import compile_model

COMAN = load_description()
KIN = kinematics(COMAN)
ELBOW = COMAN.joint_index["LElbj"]


@pytest.fixture(scope="module")
def model():
    return compile_model()


def test_a_ramp_reaches_its_target_at_the_end_of_the_period(model):
    robot = MujocoHumanoid(model)
    robot.reset()
    q = standing_pose(KIN)
    goal = q.copy()
    goal[ELBOW] -= 0.2
    robot.step_ramp(goal, 0.02)
    np.testing.assert_array_equal(robot.targets, goal)
    np.testing.assert_array_equal(robot.data.ctrl[:23], 0.0)  # no rate left over


def test_a_ramp_is_linear_between_its_ends(model):
    """One ramp over the period, or two over its halves through its midpoint: the
    same trajectory."""
    a, b = MujocoHumanoid(model), MujocoHumanoid(model)
    q = standing_pose(KIN)
    goal = q.copy()
    goal[ELBOW] -= 0.3
    a.reset(), b.reset()
    one = a.step_ramp(goal, 0.02)
    b.step_ramp(np.stack([(q + goal) / 2, goal]), 0.02)
    two = b.observation()
    np.testing.assert_allclose(one.joint_positions, two.joint_positions, atol=1e-12)


def test_servo_and_feed_forward_share_the_torque_limit(model):
    robot = MujocoHumanoid(model)
    robot.reset()
    q = standing_pose(KIN)
    ff = np.zeros(23)
    ff[ELBOW] = 40.0
    target = q.copy()
    target[ELBOW] += 0.5  # the servo alone would ask 250 N m more
    robot.step(target, 0.005, ff)
    assert robot.joint_torques[ELBOW] == pytest.approx(COMAN.torque_limit)
    with pytest.raises(StateError, match="feed-forward"):
        robot.step(q, 0.01, np.zeros(5))


def test_feed_forward_adds_to_the_servo(model):
    """At one state, the joints' actuator torque is the servo's plus the motor's."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    d.act[ELBOW] += 0.01  # a small servo error, far from the limit
    mujoco.mj_forward(model, d)
    dofs = model.jnt_dofadr[[model.joint(j).id for j in COMAN.actuated]]
    servo = d.qfrc_actuator[dofs].copy()
    ff = np.linspace(-3, 3, 23)
    d.ctrl[23:] = ff
    mujoco.mj_forward(model, d)
    np.testing.assert_allclose(d.qfrc_actuator[dofs] - servo, ff, atol=1e-9)
    assert servo[ELBOW] == pytest.approx(0.01 * model.actuator_gainprm[ELBOW, 0])


def test_stiffness_scales_at_run_time_and_reset_restores_it(model):
    robot = MujocoHumanoid(model)
    robot.reset()
    kp0 = robot.model.actuator_gainprm[:23, 0].copy()
    kv0 = robot.damping
    scale = np.ones(23)
    scale[ELBOW] = 0.04
    robot.set_stiffness(scale)
    assert robot.model.actuator_gainprm[ELBOW, 0] == pytest.approx(0.04 * kp0[ELBOW])
    assert robot.model.actuator_biasprm[ELBOW, 1] == pytest.approx(-0.04 * kp0[ELBOW])
    assert robot.damping[ELBOW] == pytest.approx(0.2 * kv0[ELBOW])
    assert model.actuator_gainprm[ELBOW, 0] == kp0[ELBOW]  # the caller's model is untouched
    robot.set_stiffness(scale.copy())  # the same scales again: the same gains
    assert robot.model.actuator_gainprm[ELBOW, 0] == pytest.approx(0.04 * kp0[ELBOW])
    robot.set_stiffness(np.ones(23))
    np.testing.assert_array_equal(robot.model.actuator_gainprm[:23, 0], kp0)
    robot.set_stiffness(scale)
    robot.reset()
    np.testing.assert_array_equal(robot.model.actuator_gainprm[:23, 0], kp0)
    with pytest.raises(StateError, match="positive"):
        robot.set_stiffness(np.zeros(23))


def test_ankle_wrenches_are_the_last_physics_steps(model):
    robot = MujocoHumanoid(model)
    robot.reset()
    obs = robot.step(standing_pose(KIN), 0.3)
    forces, torques = robot.ankle_wrenches()
    np.testing.assert_allclose(forces, obs.ankle_forces, rtol=1e-3, atol=0.1)
    np.testing.assert_allclose(torques, obs.ankle_torques, atol=0.05)
    assert robot.step_ramp(standing_pose(KIN), 0.02, observe=False) is None
