"""Where the models' masses sit on the humanoid: soles, and one map rule for every model."""

import numpy as np

from walking.robot.mass_map import BodyGeometry, MassMap


def geometry() -> BodyGeometry:
    return BodyGeometry(
        sole_offsets=np.array([[0.03, 0.0], [0.03, 0.0]]), ankle_height=0.09,
        waist_height=0.48, hips=np.array([[0.0, 0.0726, 0.0], [0.0, -0.0726, 0.0]]),
        leg_com_offsets=np.array([[0.0345, 0.001], [0.0345, -0.001]]),
        torso_com_offset=np.array([0.009, 0.0]), leg_masses=np.array([6.42, 6.42]),
        torso_mass=18.62)


def test_ankles_sit_behind_the_sole_centres_along_each_foot():
    g = geometry()
    soles = np.array([[1.0, 0.1, 0.0], [1.0, -0.1, 0.02]])
    ankles = g.ankles_of_soles(soles, np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(ankles, [[0.97, 0.1, 0.09], [1.0, -0.13, 0.11]], atol=1e-15)


def test_soles_of_ankles_undoes_ankles_of_soles():
    g = geometry()
    soles = np.array([[1.0, 0.1, 0.0], [1.0, -0.1, 0.02]])
    yaws = np.array([0.3, -1.2])
    np.testing.assert_allclose(g.soles_of_ankles(g.ankles_of_soles(soles, yaws), yaws),
                               soles[:, :2], atol=1e-15)


def test_every_model_takes_its_masses_where_the_robot_has_them():
    g = geometry()
    np.testing.assert_array_equal(MassMap.three_mass(g).torso_offset, g.torso_com_offset)
    com = np.array([0.0194, -0.0001])  # the robot's COM from its waist, standing
    np.testing.assert_array_equal(MassMap.lipm(g, com).torso_offset, com)


def test_leg_masses_turn_with_the_feet():
    mm = MassMap.three_mass(geometry())
    ankles = np.zeros((2, 3))
    hips = np.zeros((2, 3))
    legs = mm.leg_masses(ankles, hips, np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(legs, [[0.0345, 0.001], [0.001, 0.0345]], atol=1e-15)


def test_the_com_is_the_three_parts_mass_weighted_mean_turned_with_the_waist():
    g = geometry()
    legs = np.array([[0.1, 0.08], [-0.1, -0.08]])
    waist = np.array([0.02, 0.01, 0.48])
    torso = waist[:2] + [0.0, 0.009]  # the torso's COM offset turned 90 degrees
    expected = (6.42 * legs[0] + 6.42 * legs[1] + 18.62 * torso) / (2 * 6.42 + 18.62)
    np.testing.assert_allclose(g.com(legs, waist, np.pi / 2), expected, atol=1e-15)
