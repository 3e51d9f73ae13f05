"""The ZMP from the ankle F/T readings and the attitude from the IMU (``robot.sensors``)."""

from types import SimpleNamespace

import numpy as np
import pytest

from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, standing_pose
from walking.robot.rotations import matrix_to_quat, quat_to_matrix, rot_x, rot_y, rot_z
from walking.robot.sensors import (
    IMU_STAGE,
    ZMP_STAGE,
    base_orientation_from_imu,
    foot_cop,
    ft_poses_from_joints,
    measured_zmp,
    numpy_zmp_from_wrenches,
    tilt_of,
    waist_rotation_from_imu,
    zmp_from_wrenches,
)

COMAN = load_description()
KIN = kinematics(COMAN)
H = 0.025  # COMAN's F/T sites above the soles


def _reading(ground_force, point):
    """The raw F/T reading (minus the ground wrench about the site) of a point force."""
    f = np.asarray(ground_force, dtype=float)
    return -f, -np.cross(point, f)


def test_a_point_force_gives_back_its_point_as_the_cop():
    rng = np.random.default_rng(0)
    for _ in range(100):
        point = np.r_[rng.uniform(-0.1, 0.1, 2), -H]  # on the sole, below the site
        ground = np.r_[rng.normal(0.0, 20.0, 2), rng.uniform(10.0, 400.0)]
        force, torque = _reading(ground, point)
        np.testing.assert_allclose(foot_cop(force, torque, H), point, atol=1e-14)
        # A free moment about the normal does not move the centre of pressure.
        twisted = torque + [0.0, 0.0, rng.normal(0.0, 2.0)]
        np.testing.assert_allclose(foot_cop(force, twisted, H), point, atol=1e-14)


def test_the_cop_of_the_documented_formula():
    cop = foot_cop([2.0, -3.0, -100.0], [1.0, -2.0, 0.5], 0.025)
    np.testing.assert_allclose(cop, [-(-2.0 + 0.05) / -100.0, (1.0 + 0.075) / -100.0, -0.025])


def test_zmp_is_the_normal_weighted_mean_of_the_feet_cops_in_the_frame_of_the_sites():
    points = np.array([[0.03, -0.01, -H], [-0.02, 0.02, -H]])  # in each site's frame
    ground = np.array([[5.0, 1.0, 300.0], [-4.0, 2.0, 100.0]])  # in each site's frame
    rotations = np.stack([rot_z(0.4), rot_z(-0.7)])
    positions = np.array([[0.1, 0.0726, H], [-0.05, -0.0726, H]])
    forces, torques = zip(*(_reading(g, p) for g, p in zip(ground, points, strict=True)),
                          strict=True)
    zmp = zmp_from_wrenches(np.array(forces), np.array(torques), positions, rotations,
                            threshold=10.0, height=H)
    world = positions + np.einsum("fij,fj->fi", rotations, points)
    np.testing.assert_allclose(zmp, (300.0 * world[0] + 100.0 * world[1]) / 400.0, atol=1e-15)
    assert zmp[2] == pytest.approx(0.0, abs=1e-15)  # on the floor


def test_zmp_is_undefined_with_both_feet_in_the_air():
    zmp = zmp_from_wrenches(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)),
                            np.stack([np.eye(3)] * 2), threshold=10.0, height=0.025)
    assert np.isnan(zmp).all()
    # One loaded foot alone sets the ZMP.
    forces = np.array([[0.0, 0.0, -100.0], [0.0, 0.0, -2.0]])
    torques = np.array([[1.0, -2.0, 0.0], [5.0, 5.0, 0.0]])
    pos = np.array([[0.0, 0.1, 0.025], [0.0, -0.1, 0.025]])
    zmp = zmp_from_wrenches(forces, torques, pos, np.stack([np.eye(3)] * 2), threshold=10.0,
                            height=0.025)
    np.testing.assert_allclose(zmp, [-0.02, 0.1 - 0.01, 0.0], atol=1e-15)


def test_measured_zmp_takes_the_observations_site_poses_and_the_robots_threshold():
    point = np.array([0.02, -0.01, -H])
    left = _reading([0.0, 0.0, 200.0], point)
    light = _reading([0.0, 0.0, 0.5 * KIN.contact_threshold], point)  # below the threshold
    obs = SimpleNamespace(ankle_forces=np.array([left[0], light[0]]),
                          ankle_torques=np.array([left[1], light[1]]),
                          true_ft_positions=np.array([[1.0, 2.0, H], [1.0, 1.8, H]]),
                          true_ft_rotations=np.stack([np.eye(3)] * 2))
    np.testing.assert_allclose(measured_zmp(obs, KIN), [1.02, 1.99, 0.0], atol=1e-15)
    both = measured_zmp(obs, KIN, threshold=0.1 * KIN.contact_threshold)
    np.testing.assert_allclose(both[:2], [1.02, (200.0 * 1.99 + 0.5 * KIN.contact_threshold
                                                 * 1.79) / (200.0 + 0.5 * KIN.contact_threshold)])
    elsewhere = (np.zeros((2, 3)), np.stack([np.eye(3)] * 2))
    np.testing.assert_allclose(measured_zmp(obs, KIN, elsewhere), [0.02, -0.01, -H],
                               atol=1e-15)


def test_ft_sites_of_the_standing_pose_are_above_the_soles_under_the_hips():
    positions, rotations = ft_poses_from_joints(KIN, standing_pose(KIN))
    for leg, p, R in zip(KIN.legs, positions, rotations, strict=True):
        np.testing.assert_allclose(p, [leg.hip[0], leg.hip[1],
                                       -COMAN.stand_waist_height + KIN.ft_height], atol=1e-12)
        np.testing.assert_allclose(R, np.eye(3), atol=1e-12)
    Rw = rot_z(0.3) @ rot_y(0.1) @ rot_x(-0.05)
    turned, turned_R = ft_poses_from_joints(KIN, standing_pose(KIN), Rw)
    np.testing.assert_allclose(turned, positions @ Rw.T, atol=1e-15)
    np.testing.assert_allclose(turned_R, Rw @ rotations, atol=1e-15)


def test_base_orientation_from_imu_inverts_the_mounting():
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.normal(size=4)
        q *= np.sign(q[0]) / np.linalg.norm(q)
        R_waist = quat_to_matrix(q)
        imu = matrix_to_quat(R_waist @ KIN.imu_in_root)
        np.testing.assert_allclose(base_orientation_from_imu(KIN, imu), q, atol=1e-12)


def test_the_waist_rotation_from_the_imu_is_the_numpy_one_to_the_bit(monkeypatch):
    """Compiled or not (``TMH_COMPILED=0``), the IMU's attitude of the waist is
    quat_to_matrix(base_orientation_from_imu(...)): where the kernel runs, to the bit."""
    rng = np.random.default_rng(4)
    readings = [rng.normal(size=4) for _ in range(300)] + [np.array([0.5, 0.5, 0.5, 0.5])]
    compiled = IMU_STAGE.path(KIN) == "compiled"
    for q in readings:
        expected = quat_to_matrix(base_orientation_from_imu(KIN, q))
        got = waist_rotation_from_imu(KIN, q)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
        assert not compiled or got.tobytes() == expected.tobytes()
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(IMU_STAGE, "_chosen", {})
    assert IMU_STAGE.path(KIN) == "numpy"
    assert (waist_rotation_from_imu(KIN, readings[0]).tobytes()
            == quat_to_matrix(base_orientation_from_imu(KIN, readings[0])).tobytes())


def test_the_compiled_zmp_is_the_numpy_one_to_the_bit():
    rng = np.random.default_rng(8)
    compiled = ZMP_STAGE.path() == "compiled"
    for _ in range(500):
        forces = rng.normal(0.0, 50.0, (2, 3))
        forces[:, 2] = rng.uniform(-300.0, 30.0, 2)
        args = (forces, rng.normal(0.0, 4.0, (2, 3)), rng.normal(size=(2, 3)),
                np.array([quat_to_matrix(rng.normal(size=4)) for _ in range(2)]))
        expected = numpy_zmp_from_wrenches(*args, threshold=20.0, height=0.03)
        got = zmp_from_wrenches(*args, threshold=20.0, height=0.03)
        assert np.array_equal(got, expected, equal_nan=True)
        assert not compiled or got.tobytes() == expected.tobytes()


def test_an_upright_waist_reads_comans_imu_mounting():
    # x_imu = y_waist, y_imu = z_waist, z_imu = x_waist: the IMU quaternion of an
    # upright waist is (1, 1, 1, 1) / 2 (what the simulated IMU reads standing).
    np.testing.assert_allclose(base_orientation_from_imu(KIN, [0.5, 0.5, 0.5, 0.5]),
                               [1.0, 0.0, 0.0, 0.0], atol=1e-11)  # rpy to 11 digits


def test_tilt_of_known_rotations():
    assert tilt_of(np.eye(3)) == 0.0
    for a in (0.1, 0.5, 1.2, 3.0):
        assert tilt_of(rot_x(a)) == pytest.approx(a, abs=1e-12)
        assert tilt_of(rot_y(-a)) == pytest.approx(a, abs=1e-12)
        assert tilt_of(rot_z(2.0) @ rot_x(a) @ rot_z(-1.0)) == pytest.approx(a, abs=1e-12)
    assert tilt_of(rot_z(1.3)) == pytest.approx(0.0, abs=1e-12)  # heading is not tilt
    assert tilt_of(rot_x(np.pi)) == pytest.approx(np.pi)
    assert tilt_of(rot_x(0.3).ravel()) == pytest.approx(0.3)  # MuJoCo's flat xmat
    assert tilt_of(np.diag([1.0, 1.0, 1.0 + 1e-15])) == 0.0  # rounding past 1 is no NaN
