"""Feed-forward torques (walking.sim.mujoco.feedforward) against MuJoCo's own inverse
dynamics, and what they do for the standing robot."""

import mujoco
import numpy as np
import pytest

from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, leg_ik, standing_pose
from walking.sim.mujoco.feedforward import InverseDynamics
from walking.sim.mujoco.humanoid import MujocoHumanoid
from walking.sim.mujoco.model import compile_model

COMAN = load_description()
KIN = kinematics(COMAN)


@pytest.fixture(scope="module")
def floorless():
    return compile_model(COMAN, floor=False)


def _lean(dx: float, dy: float) -> np.ndarray:
    """The standing pose with the waist moved (dx, dy) over the feet."""
    q = standing_pose(KIN)
    for g in KIN.legs:
        q[g.indices] = leg_ik(g, [g.hip[0] - dx, g.hip[1] - dy,
                                  g.ankle_to_sole - COMAN.stand_waist_height])
    return q


def _inverse(model, qpos, qvel, qacc, shares, cops):
    """mj_inverse's generalized force less the feet's planned forces' (mj_applyFT)."""
    d = mujoco.MjData(model)
    d.qpos[:], d.qvel[:], d.qacc[:] = qpos, qvel, qacc
    mujoco.mj_inverse(model, d)
    weight = model.body_subtreemass[1] * -model.opt.gravity[2]
    external = np.zeros(model.nv)
    for leg, share, cop in zip(COMAN.legs, shares, cops, strict=True):
        mujoco.mj_applyFT(model, d, np.array([0.0, 0.0, share * weight]), np.zeros(3), cop,
                          model.body(leg.sole_plate).id, external)
    return d.qfrc_inverse - external


@pytest.mark.parametrize("lean, shares", [((0.0, 0.0), (0.5, 0.5)),
                                          ((0.01, 0.02), (0.7, 0.3)),
                                          ((0.0, 0.07), (1.0, 0.0))])
def test_static_feed_forward_matches_mj_inverse(floorless, lean, shares):
    """On a static pose the torques are mj_inverse's joint rows, and its floating base
    rows vanish when the feet's loads hold the robot's COM."""
    m = floorless
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qpos[7:] = _lean(*lean)
    mujoco.mj_forward(m, d)
    com = d.subtree_com[1]
    soles = np.array([d.site(leg.sole_frame).xpos for leg in COMAN.legs])
    # centres of pressure whose weighted mean is under the COM
    cops = soles.copy()
    cops[:, 0] = com[0]
    s = np.array(shares)
    if s.min() > 0:
        cops[:, 1] += (com[1] - s @ soles[:, 1])
    else:
        cops[np.argmax(s), 1] = com[1]
    inverse = InverseDynamics(m, COMAN)
    tau = inverse.torques(d.qpos[:3], d.qpos[3:7], d.qpos[7:], s, cops)
    expected = _inverse(m, d.qpos, np.zeros(m.nv), np.zeros(m.nv), s, cops)
    np.testing.assert_allclose(tau, expected[6:], atol=1e-9)
    np.testing.assert_allclose(expected[:6], 0.0, atol=1e-6)
    assert inverse.ground_force == pytest.approx([0.0, 0.0, inverse.weight])


def test_dynamic_feed_forward_matches_mj_inverse(floorless):
    """With velocities and accelerations and no feet loaded (in the air), the torques
    are mj_inverse's: M qdd + c, armature included."""
    m = floorless
    rng = np.random.default_rng(3)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qpos[7:] = _lean(0.01, -0.01)
    qvel, qacc = rng.normal(0, 0.5, m.nv), rng.normal(0, 3.0, m.nv)
    inverse = InverseDynamics(m, COMAN)
    tau = inverse.torques(d.qpos[:3], d.qpos[3:7], d.qpos[7:], [0.0, 0.0], np.zeros((2, 3)),
                          qvel[:6], qvel[6:], qacc[:6], qacc[6:])
    dd = mujoco.MjData(m)
    dd.qpos[:], dd.qvel[:], dd.qacc[:] = d.qpos, qvel, qacc
    mujoco.mj_inverse(m, dd)
    passive = dd.qfrc_passive  # mj_inverse subtracts the joints' passive damping
    np.testing.assert_allclose(tau, (dd.qfrc_inverse + passive)[6:], atol=1e-8)


def test_the_feed_forward_holds_the_standing_pose_without_sag():
    """Standing on the floor with the static feed-forward the joints sit on their
    targets; with the impedance alone they sag under the weight."""
    q = standing_pose(KIN)
    errors = {}
    for with_ff in (False, True):
        robot = MujocoHumanoid(description=COMAN)
        obs = robot.reset()
        inverse = InverseDynamics(robot.model, COMAN)
        for _ in range(100):
            ff = None
            if with_ff:
                cops = obs.true_sole_positions.copy()
                cops[:, 0] = obs.true_com[0]
                ff = inverse.torques(obs.true_waist_position, obs.true_waist_quat,
                                     obs.joint_positions, [0.5, 0.5], cops)
            obs = robot.step(q, 0.01, ff)
        errors[with_ff] = np.abs(obs.joint_positions - q).max()
        assert robot.fallen() is None
    assert errors[False] > 0.005  # the knees sag under the weight (half a degree)
    assert errors[True] < 0.1 * errors[False]


def test_the_planned_rates_leave_the_stabilizers_offsets_out():
    """A stabilizer's height offsets move the commanded feet but not the plan: the
    dynamic feed-forward differentiates the plan only, so it stays the static one
    (differentiating the feedback closed a loop that shook the standing robot)."""
    from dataclasses import replace

    from walking.robot.command import PoseTargets
    from walking.sim.mujoco.feedforward import PlannedFeedforward

    model = compile_model(COMAN)
    stand = standing_pose(KIN)
    soles = np.array([[[g.hip[0], g.hip[1], 0.0] for g in KIN.legs]])
    plan = PoseTargets(np.array([0.02]), np.array([[0.0, 0.0, COMAN.stand_waist_height]]),
                       np.zeros(1), soles + [0.0, 0.0, KIN.legs[0].ankle_to_sole],
                       np.zeros((1, 2)), soles, np.zeros((1, 2)), np.zeros(1, bool),
                       np.zeros(1, int))
    cops = soles[0].copy()
    damping = np.zeros(len(COMAN.actuated))
    static = PlannedFeedforward(model, COMAN, KIN, stand, 0.02, dynamic=False)
    dynamic = PlannedFeedforward(model, COMAN, KIN, stand, 0.02, dynamic=True)
    for k, lift in enumerate([0.0, 0.004, -0.004, 0.004]):
        ankles = plan.ankles.copy()
        ankles[0, :, 2] += [lift, -lift]  # a force difference control's offsets
        moved = replace(plan, ankles=ankles)
        args = (stand, (0.0, 0.0), np.array([0.5, 0.5]), cops, damping)
        np.testing.assert_allclose(dynamic.torques(moved, *args, planned=plan),
                                   static.torques(moved, *args), atol=1e-9, err_msg=str(k))
    assert np.abs(dynamic.torques(moved, *args) - static.torques(moved, *args)).max() > 1.0


def test_the_plans_joint_targets_from_the_caller_give_the_same_torques():
    """``planned_q`` (the caller's batched IK of the plan) is the IK it would solve."""
    from walking.robot.command import PoseTargets
    from walking.robot.ik import joint_targets
    from walking.sim.mujoco.feedforward import PlannedFeedforward

    model = compile_model(COMAN)
    stand = standing_pose(KIN)
    soles = np.array([[[g.hip[0], g.hip[1], 0.0] for g in KIN.legs]])
    feeds = [PlannedFeedforward(model, COMAN, KIN, stand, 0.02) for _ in range(2)]
    for k, dx in enumerate([0.0, 0.003, 0.007]):
        plan = PoseTargets(np.array([0.02 * (k + 1)]),
                           np.array([[dx, 0.0, COMAN.stand_waist_height]]), np.zeros(1),
                           soles + [0.0, 0.0, KIN.legs[0].ankle_to_sole], np.zeros((1, 2)),
                           soles, np.zeros((1, 2)), np.zeros(1, bool), np.zeros(1, int))
        args = (stand, (0.01, 0.0), np.array([0.5, 0.5]), soles[0].copy(),
                np.ones(len(COMAN.actuated)))
        q_plan = joint_targets(KIN, plan, stand)[0][-1]
        assert (feeds[0].torques(plan, *args, planned=plan).tobytes()
                == feeds[1].torques(plan, *args, planned=plan, planned_q=q_plan).tobytes())
