"""Planar rotations and headings (walking.planar)."""

import numpy as np
import pytest

from walking.planar import mean_yaw, rot2, rotate, wrap


def test_rotations_and_angles():
    np.testing.assert_allclose(rotate(np.pi / 2, [1.0, 0.0]), [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(rot2(np.array([0.3]))[0] @ [1.0, 2.0], rotate(0.3, [1.0, 2.0]))
    assert mean_yaw(np.array([3.1, -3.1])) == pytest.approx(np.pi, abs=1e-12)
    assert wrap(2 * np.pi + 0.1) == pytest.approx(0.1)


def test_rotate_of_one_float_angle_and_vector_is_numpys_bit_for_bit():
    rng = np.random.default_rng(0)
    for yaw, v in zip(rng.uniform(-10.0, 10.0, 2000), rng.normal(size=(2000, 2)), strict=True):
        c, s = np.cos(np.float64(yaw)), np.sin(np.float64(yaw))
        expected = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])
        assert rotate(float(yaw), v).tobytes() == expected.tobytes()
