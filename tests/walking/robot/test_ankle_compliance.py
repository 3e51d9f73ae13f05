"""Foot damping control: signs, equilibrium, leak in the air and clipping."""

import numpy as np

from walking.robot.ankle_compliance import (
    AnkleCompliance,
    ComplianceGains,
    planned_points,
    torque_errors,
)

H = 0.025
DT = 0.02


def readings(cops: np.ndarray, normal: float = 150.0, shear: tuple = (0.0, 0.0)):
    """Raw F/T readings (minus the ground wrench) for ground forces at ``cops`` (2, 2)."""
    forces, torques = [], []
    for c in cops:
        f_g = np.array([*shear, normal])
        p = np.array([c[0], c[1], -H])
        t_g = np.cross(p, f_g)  # about the site
        forces.append(-f_g)
        torques.append(-t_g)
    return np.array(forces), np.array(torques)


def test_no_error_at_the_planned_cop_gives_zero_offsets():
    points = np.array([[0.03, 0.01], [0.02, -0.01]])
    forces, torques = readings(points, shear=(5.0, -3.0))
    error, normal = torque_errors(forces, torques, points, H)
    np.testing.assert_allclose(error, 0.0, atol=1e-12)
    np.testing.assert_allclose(normal, 150.0)
    c = AnkleCompliance(ComplianceGains(), H)
    for _ in range(20):
        offsets = c.update(forces, torques, points, DT)
    np.testing.assert_allclose(offsets, 0.0, atol=1e-12)


def test_cop_behind_turns_toes_down_and_left_turns_sole_right():
    points = np.zeros((2, 2))
    # left foot: CoP behind the planned point; right foot: CoP to its left
    forces, torques = readings(np.array([[-0.05, 0.0], [0.0, 0.03]]))
    error, _ = torque_errors(forces, torques, points, H)
    np.testing.assert_allclose(error, [[0.0, 150 * 0.05], [150 * 0.03, 0.0]], atol=1e-12)
    offsets = AnkleCompliance(ComplianceGains(), H).update(forces, torques, points, DT)
    assert offsets[0, 1] > 0 and abs(offsets[0, 0]) < 1e-12  # more AnkSag: toes down
    assert offsets[1, 0] > 0 and abs(offsets[1, 1]) < 1e-12  # more AnkLat
    # the rate is the torque error over the damping (leak aside)
    g = ComplianceGains()
    assert np.isclose(offsets[0, 1], DT * 150 * 0.05 / g.damping_nms / (1 + DT / g.leak_s))


def test_offsets_leak_to_zero_in_the_air():
    g = ComplianceGains()
    c = AnkleCompliance(g, H)
    forces, torques = readings(np.array([[-0.05, 0.02], [-0.05, 0.02]]))
    for _ in range(10):
        c.update(forces, torques, np.zeros((2, 2)), DT)
    assert np.all(np.abs(c.offsets) > 0)
    air_f, air_t = readings(np.array([[-0.05, 0.02], [0.0, 0.0]]), normal=g.contact_n / 2)
    for _ in range(int(1.0 / DT)):
        offsets = c.update(air_f, air_t, np.zeros((2, 2)), DT)
    np.testing.assert_allclose(offsets, 0.0, atol=1e-6)


def test_offsets_are_clipped():
    g = ComplianceGains(max_rad=0.05)
    c = AnkleCompliance(g, H)
    forces, torques = readings(np.array([[-0.1, 0.05], [0.1, -0.05]]), normal=400.0)
    for _ in range(200):
        offsets = c.update(forces, torques, np.zeros((2, 2)), DT)
    np.testing.assert_allclose(np.abs(offsets), 0.05)
    np.testing.assert_allclose(np.sign(offsets), [[1, 1], [-1, -1]])


def test_planned_points_in_the_foot_frame():
    soles = np.array([[1.0, 0.1, 0.0], [1.0, -0.1, 0.0]])
    cops = soles + np.array([[0.0, 0.02, 0.0], [0.0, 0.0, 0.0]])
    offsets = np.array([[0.03, 0.0], [0.03, 0.0]])
    p = planned_points(cops, soles, np.array([np.pi / 2, 0.0]), offsets)
    # a 90 degree heading: the plan's +y is the foot's +x
    np.testing.assert_allclose(p, [[0.05, 0.0], [0.03, 0.0]], atol=1e-12)


def test_torque_errors_are_the_cross_products_bit_for_bit():
    """The float arithmetic is np.cross's, rounding included."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        forces, torques = rng.normal(0.0, 100.0, (2, 3)), rng.normal(0.0, 5.0, (2, 3))
        points, height = rng.normal(0.0, 0.05, (2, 2)), rng.uniform(0.01, 0.1)
        p = np.concatenate([points, np.full((2, 1), -height)], axis=1)
        about = -torques - np.cross(p, -forces)
        got, normal = torque_errors(forces, torques, points, height)
        assert got.tobytes() == about[:, :2].tobytes()
        assert normal.tobytes() == (-forces[:, 2]).tobytes()
