"""The MuJoCo humanoid built from COMAN's description: structure, standing, sensors,
pushes."""

import math

import mujoco
import numpy as np
import pytest

from walking.exceptions import StateError
from walking.robot.description import FEET, load_description
from walking.robot.kinematics import kinematics, leg_fk, leg_ik, standing_pose
from walking.robot.rotations import quat_to_matrix
from walking.robot.sensors import (
    base_orientation_from_imu,
    ft_poses_from_joints,
    measured_zmp,
    tilt_of,
)
from walking.sim.mujoco.humanoid import MujocoHumanoid
from walking.sim.mujoco.model import compile_model
from walking.sim.mujoco.names import STAND_KEYFRAME

COMAN = load_description()
KIN = kinematics(COMAN)
LEGS = dict(zip(FEET, KIN.legs, strict=True))
STAND_WAIST_HEIGHT = COMAN.stand_waist_height
LEG_JOINTS = {leg.side: leg.joints for leg in COMAN.legs}
JOINT_INDEX = COMAN.joint_index
ROOT_BODY = COMAN.root


def stand_joint_angles() -> np.ndarray:
    return standing_pose(KIN)


@pytest.fixture(scope="module")
def model():
    return compile_model()


@pytest.fixture()
def robot(model):
    return MujocoHumanoid(model)


def _lean_targets(dx: float, dy: float) -> np.ndarray:
    """Stand targets with the waist moved (dx, dy) over the (fixed) feet."""
    q = stand_joint_angles()
    for g in KIN.legs:
        ankle = [g.hip[0] - dx, g.hip[1] - dy, g.ankle_to_sole - STAND_WAIST_HEIGHT]
        q[g.indices] = leg_ik(g, ankle)
    return q


def _contact_zmp(m, d) -> np.ndarray:
    """Centre of pressure (x, y) of the sole contacts from ``mj_contactForce``."""
    f6 = np.zeros(6)
    num, den = np.zeros(2), 0.0
    soles = {m.geom(leg.sole_geom).id for leg in COMAN.legs}
    for i in range(d.ncon):
        c = d.contact[i]
        assert {c.geom1, c.geom2} & soles
        mujoco.mj_contactForce(m, d, i, f6)
        fz = abs((c.frame.reshape(3, 3).T @ f6[:3])[2])
        num += fz * c.pos[:2]
        den += fz
    return num / den


# --- structure ---------------------------------------------------------------


def test_sizes_and_mass(model):
    assert model.nu == 2 * 23  # a servo and a feed-forward motor per joint
    assert model.na == 23  # the servos' targets
    assert model.nq == 30
    assert model.nv == 29
    total = model.body_subtreemass[model.body(ROOT_BODY).id]
    assert total == pytest.approx(31.46, abs=0.2)
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert [model.actuator(i).name for i in range(23)] == list(COMAN.actuated)
    assert [model.actuator(23 + i).name for i in range(23)] == [
        f"{name}_ff" for name in COMAN.actuated]
    # qpos follows actuator order after the free joint.
    for i, name in enumerate(COMAN.actuated):
        assert model.jnt_qposadr[model.joint(name).id] == 7 + i


def test_joints_limits_and_actuators(model):
    table = COMAN.joints
    for i, name in enumerate(COMAN.actuated):
        j = model.joint(name)
        assert j.type[0] == mujoco.mjtJoint.mjJNT_HINGE
        assert model.jnt_limited[j.id]
        np.testing.assert_allclose(j.range, [table[name].lower, table[name].upper])
        np.testing.assert_allclose(j.axis, table[name].axis)
        assert model.dof_armature[j.dofadr[0]] == 0.02
        assert model.dof_damping[j.dofadr[0]] == 0.5
        leg = name in LEG_JOINTS["left"] + LEG_JOINTS["right"]
        kp, kv = (1000.0, 20.0) if leg else (500.0, 10.0)
        assert model.actuator_trnid[i, 0] == j.id
        assert model.actuator_trnid[23 + i, 0] == j.id
        assert model.actuator_dyntype[i] == mujoco.mjtDyn.mjDYN_INTEGRATOR
        assert model.actuator_gainprm[i, 0] == kp
        np.testing.assert_allclose(model.actuator_biasprm[i, :3], [0, -kp, -kv])
        np.testing.assert_allclose(model.actuator_actrange[i], j.range)
        assert model.actuator_gainprm[23 + i, 0] == 1.0  # the motor's torque is its control
        # servo and motor together are clamped to the torque limit at the joint
        assert model.jnt_actfrclimited[j.id]
        np.testing.assert_allclose(model.jnt_actfrcrange[j.id], [-50.0, 50.0])


def test_only_soles_and_floor_collide(model):
    def can_collide(a, b):
        return bool(model.geom_contype[a] & model.geom_conaffinity[b]
                    or model.geom_contype[b] & model.geom_conaffinity[a])

    pairs = {
        frozenset((model.geom(a).name, model.geom(b).name))
        for a in range(model.ngeom) for b in range(a + 1, model.ngeom)
        if can_collide(a, b)
    }
    assert pairs == {frozenset(("floor", leg.sole_geom)) for leg in COMAN.legs}
    # Geoms add no mass: every body weighs what links.csv says.
    links = COMAN.links
    for b in range(1, model.nbody):
        name = model.body(b).name
        assert model.body_mass[b] == (links[name].mass if name in links else 0.0)
    for leg in COMAN.legs:
        g = model.geom(leg.sole_geom)
        np.testing.assert_allclose(g.size, [0.1, 0.05, 0.02])
        np.testing.assert_allclose(g.friction, [1.0, 0.005, 0.0001])
        np.testing.assert_allclose(g.solref, [0.005, 1.0])
        assert g.condim[0] == 3
    # The visual shapes make a robot out of more than the soles.
    assert model.ngeom > 20


def test_stand_keyframe_has_feet_flat_on_the_floor(model):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(STAND_KEYFRAME).id)
    mujoco.mj_forward(model, d)
    q = d.qpos[7:]
    np.testing.assert_array_equal(d.act, q)  # the servos' targets
    np.testing.assert_array_equal(d.ctrl, 0.0)
    assert q[JOINT_INDEX["LKneeSag"]] == pytest.approx(0.838, abs=1e-3)
    assert q[JOINT_INDEX["LShLat"]] == pytest.approx(0.15)
    assert q[JOINT_INDEX["RShLat"]] == pytest.approx(-0.15)
    assert q[JOINT_INDEX["RElbj"]] == pytest.approx(-0.4)
    assert d.body(ROOT_BODY).xpos[2] == pytest.approx(0.48)
    for leg, g in zip(COMAN.legs, KIN.legs, strict=True):
        site = d.site(leg.sole_frame)
        assert site.xpos[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(site.xmat.reshape(3, 3), np.eye(3), atol=1e-12)
        np.testing.assert_allclose(site.xpos[:2], g.hip[:2], atol=1e-12)


# --- kinematics against MuJoCo -------------------------------------------------


def test_numpy_leg_fk_matches_mujoco(model):
    d = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        d.qpos[:7] = [0.1, -0.2, 0.7, 1, 0, 0, 0]
        d.qpos[7:] = stand_joint_angles() + rng.uniform(-0.3, 0.3, 23)
        mujoco.mj_kinematics(model, d)
        waist = d.body(ROOT_BODY)
        Rw = waist.xmat.reshape(3, 3)
        for leg, g in zip(COMAN.legs, KIN.legs, strict=True):
            ankle, R_foot = leg_fk(g, d.qpos[7:][g.indices])
            foot = d.body(leg.foot)
            rel = Rw.T @ (foot.xpos - waist.xpos)
            np.testing.assert_allclose(rel, ankle, atol=1e-12)
            rot = Rw.T @ foot.xmat.reshape(3, 3)
            np.testing.assert_allclose(rot, R_foot, atol=1e-12)


# --- standing ------------------------------------------------------------------


def test_stands_ten_seconds(robot):
    obs0 = robot.reset()
    q = stand_joint_angles()
    heights, tilts, peak_torque = [], [], 0.0
    for _ in range(1000):
        obs = robot.step(q, 0.01)
        assert robot.fallen() is None
        heights.append(obs.true_waist_position[2])
        tilts.append(tilt_of(quat_to_matrix(obs.true_waist_quat)))
        peak_torque = max(peak_torque, np.abs(robot.joint_torques).max())
    assert obs.time == pytest.approx(10.0)
    assert np.abs(np.array(heights) - STAND_WAIST_HEIGHT).max() < 0.02
    assert max(tilts) < math.radians(1.0)
    slide = np.linalg.norm(obs.true_sole_positions - obs0.true_sole_positions, axis=1)
    assert slide.max() < 0.003
    assert peak_torque < COMAN.torque_limit
    np.testing.assert_allclose(obs.joint_positions, q, atol=0.01)
    assert np.abs(obs.joint_velocities).max() < 1e-3
    assert np.abs(obs.true_com_velocity).max() < 1e-3
    # Standing still: the feet carry the weight equally.
    weight = robot.model.body_subtreemass[1] * 9.81
    np.testing.assert_allclose(-obs.ankle_forces[:, 2], weight / 2, rtol=0.01)


def test_reset_is_repeatable(robot):
    q = stand_joint_angles()
    robot.reset()
    a = robot.step(q, 0.05)
    robot.reset()
    b = robot.step(q, 0.05)
    np.testing.assert_array_equal(a.joint_positions, b.joint_positions)
    np.testing.assert_array_equal(a.true_com, b.true_com)


def test_step_checks_targets(robot):
    robot.reset()
    with pytest.raises(StateError):
        robot.step(np.zeros(12), 0.01)
    with pytest.raises(StateError):
        robot.step(np.full(23, np.nan), 0.01)


# --- sensors -------------------------------------------------------------------


def test_imu_upright(robot):
    robot.reset()
    obs = robot.step(stand_joint_angles(), 0.5)
    np.testing.assert_allclose(obs.accelerometer, [0.0, 9.81, 0.0], atol=0.1)
    np.testing.assert_allclose(obs.imu_quat, [0.5, 0.5, 0.5, 0.5], atol=0.01)
    np.testing.assert_allclose(obs.gyro, 0.0, atol=0.05)
    waist = base_orientation_from_imu(KIN, obs.imu_quat)
    np.testing.assert_allclose(quat_to_matrix(waist), np.eye(3), atol=0.01)
    np.testing.assert_allclose(waist, obs.true_waist_quat, atol=1e-9)


@pytest.mark.parametrize("lean", [(0.0, 0.0), (0.02, 0.0), (-0.02, 0.0), (0.0, 0.015),
                                  (0.015, -0.015)])
def test_measured_zmp_matches_contact_forces(robot, lean):
    stand = robot.reset().true_com  # the ZMP when standing still
    q = _lean_targets(*lean)  # a step change: the robot sways, then settles
    for _ in range(40):
        obs = robot.step(q, 0.05)
        zmp = measured_zmp(obs, KIN)
        assert zmp[2] == pytest.approx(0.0, abs=1e-3)
        np.testing.assert_allclose(zmp[:2], _contact_zmp(robot.model, robot.data),
                                   atol=1e-3)
    # Settled: the ZMP is under the COM, moved the way the waist moved.
    np.testing.assert_allclose(zmp[:2], obs.true_com[:2], atol=0.01)
    for axis in (0, 1):
        if lean[axis]:
            assert (zmp - stand)[axis] * np.sign(lean[axis]) > 0.005


def test_zmp_from_kinematics_and_imu_matches_ground_truth(robot):
    robot.reset()
    obs = robot.step(_lean_targets(0.015, 0.01), 0.3)
    R_waist = quat_to_matrix(base_orientation_from_imu(KIN, obs.imu_quat))
    pos, rot = ft_poses_from_joints(KIN, obs.joint_positions, R_waist)
    np.testing.assert_allclose(pos + obs.true_waist_position, obs.true_ft_positions,
                               atol=1e-9)
    np.testing.assert_allclose(rot, obs.true_ft_rotations, atol=1e-9)
    relative = measured_zmp(obs, KIN, (pos, rot))
    np.testing.assert_allclose(relative + obs.true_waist_position, measured_zmp(obs, KIN),
                               atol=1e-9)


# --- pushes ---------------------------------------------------------------------


def test_push_changes_momentum_by_its_impulse(robot):
    robot.reset()
    q = stand_joint_angles()
    obs = robot.step(q, 0.5)
    mass = robot.model.body_subtreemass[1]
    p0 = mass * obs.true_com_velocity
    robot.push([100.0, 0.0, 0.0], 0.1)
    ground = np.zeros(3)  # impulse of the ground reaction, from the F/T sensors
    for _ in range(100):
        reaction = -np.einsum("fij,fj->i", obs.true_ft_rotations, obs.ankle_forces)
        ground += robot.dt * reaction
        obs = robot.step(q, 0.001)
        np.testing.assert_array_equal(obs.push_force, [100.0, 0.0, 0.0])
    dv = obs.true_com_velocity - p0 / mass
    impulse = 100.0 * 0.1
    # Roughly impulse / mass forward (the feet's friction takes part of it) ...
    assert 0.3 * impulse / mass < dv[0] < impulse / mass
    # ... and exactly so once the ground's impulse is counted.
    assert mass * dv[0] == pytest.approx(impulse + ground[0], rel=0.01)
    obs = robot.step(q, 0.01)
    np.testing.assert_array_equal(obs.push_force, 0.0)
    obs = robot.step(q, 2.0)
    assert robot.fallen() is None


def test_push_in_free_fall_is_impulse_over_mass():
    robot = MujocoHumanoid(compile_model(floor=False))
    obs = robot.reset()
    v0 = obs.true_com_velocity
    robot.set_push(0.0, 0.1, [100.0, -50.0, 0.0])
    obs = robot.step(stand_joint_angles(), 0.15)
    mass = robot.model.body_subtreemass[1]
    np.testing.assert_allclose((obs.true_com_velocity - v0)[:2], [10 / mass, -5 / mass],
                               rtol=1e-4)


def test_push_window_inside_a_control_period_is_exact(model):
    q = stand_joint_angles()
    coarse, fine = MujocoHumanoid(model), MujocoHumanoid(model)
    for r in (coarse, fine):
        r.reset()
        r.set_push(0.0135, 0.0542, [80.0, 30.0, 0.0])
    for _ in range(10):
        a = coarse.step(q, 0.01)
    for _ in range(100):
        b = fine.step(q, 0.001)
    np.testing.assert_array_equal(a.true_com_velocity, b.true_com_velocity)
    np.testing.assert_array_equal(coarse.data.qpos, fine.data.qpos)


def test_strong_push_is_detected_as_a_fall(robot):
    robot.reset()
    q = stand_joint_angles()
    robot.step(q, 0.3)
    robot.push([400.0, 0.0, 0.0], 0.1)
    reasons = set()
    for _ in range(200):
        robot.step(q, 0.01)
        if (why := robot.fallen()) is not None:
            reasons.add(why)
            break
    assert reasons & {"tilt", "waist_low"}
