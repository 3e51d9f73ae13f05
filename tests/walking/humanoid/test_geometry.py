"""Where the models' masses sit on the humanoid: rotations, soles, the three-mass map."""

import numpy as np
import pytest

from walking.humanoid.geometry import BodyGeometry, MassMap, mean_yaw, rot2, rotate, wrap


def geometry() -> BodyGeometry:
    return BodyGeometry(
        sole_offsets=np.array([[0.03, 0.0], [0.03, 0.0]]), ankle_height=0.09,
        waist_height=0.48, hips=np.array([[0.0, 0.0726, 0.0], [0.0, -0.0726, 0.0]]),
        leg_com_offsets=np.array([[0.0345, 0.001], [0.0345, -0.001]]),
        torso_com_offset=np.array([0.009, 0.0]), leg_masses=np.array([6.42, 6.42]),
        torso_mass=18.62)


def test_rotations_and_angles():
    np.testing.assert_allclose(rotate(np.pi / 2, [1.0, 0.0]), [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(rot2(np.array([0.3]))[0] @ [1.0, 2.0], rotate(0.3, [1.0, 2.0]))
    assert mean_yaw(np.array([3.1, -3.1])) == pytest.approx(np.pi, abs=1e-12)
    assert wrap(2 * np.pi + 0.1) == pytest.approx(0.1)


def test_ankles_sit_behind_the_sole_centres_along_each_foot():
    g = geometry()
    soles = np.array([[1.0, 0.1, 0.0], [1.0, -0.1, 0.02]])
    ankles = g.ankles_of_soles(soles, np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(ankles, [[0.97, 0.1, 0.09], [1.0, -0.13, 0.11]], atol=1e-15)


def test_three_mass_hip_shift_balances_the_model_on_the_plan_hip():
    g = geometry()
    mm = MassMap.three_mass(g)
    hip = np.array([0.03, 0.0])  # the plan's hip: the middle of the sole centres
    soles = np.array([[0.03, 0.0726, 0.0], [0.03, -0.0726, 0.0]])
    waist = hip + mm.hip_shift
    ankles = g.ankles_of_soles(soles, np.zeros(2))
    legs = mm.leg_masses(ankles, mm.hip_centres(waist, 0.0), np.zeros(2))
    torso = waist + mm.torso_offset
    masses = np.array([g.leg_masses[0], g.torso_mass, g.leg_masses[1]])
    zmp = masses @ np.stack([legs[0], torso, legs[1]]) / masses.sum()
    np.testing.assert_allclose(zmp, hip, atol=1e-12)
    assert mm.hip_shift[0] == pytest.approx(-0.0166, abs=5e-4)  # the waist 1.4 cm ahead


def test_lipm_map_puts_the_com_at_the_waist():
    mm = MassMap.lipm(geometry())
    np.testing.assert_array_equal(mm.torso_offset, 0.0)
    np.testing.assert_array_equal(mm.hip_shift, 0.0)


def test_leg_masses_turn_with_the_feet():
    mm = MassMap.three_mass(geometry())
    ankles = np.zeros((2, 3))
    hips = np.zeros((2, 3))
    legs = mm.leg_masses(ankles, hips, np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(legs, [[0.0345, 0.001], [0.001, 0.0345]], atol=1e-15)
