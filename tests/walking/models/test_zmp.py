"""Tests of the ZMP of point masses, eq. (4), and of the models' ZMP output rows."""

import numpy as np
import pytest

from walking.models import GRAVITY, LipmModel, ThreeMassModel, zmp_of_masses


def _moment_residual(p, masses, c, c_ddot, z, z_ddot, g=GRAVITY):
    """Moment of gravity and inertia about the ZMP, sum m ((z'' + g)(c - p) - z c'')."""
    weight = masses * (z_ddot + g)
    return np.sum(weight[:, None] * (c - p) - (masses * z)[:, None] * c_ddot, axis=0)


def test_zmp_balances_moments_with_vertical_accelerations():
    rng = np.random.default_rng(0)
    for n in (1, 3, 5):
        masses = rng.uniform(1.0, 40.0, n)
        c = rng.uniform(-0.5, 0.5, (n, 2))
        c_ddot = rng.uniform(-3.0, 3.0, (n, 2))
        z = rng.uniform(0.1, 1.5, n)
        z_ddot = rng.uniform(-2.0, 2.0, n)
        p = zmp_of_masses(masses, c, c_ddot, z, z_ddot)
        assert p.shape == (2,)
        np.testing.assert_allclose(_moment_residual(p, masses, c, c_ddot, z, z_ddot), 0.0,
                                   atol=1e-10)


def test_zmp_of_static_masses_is_their_centre_of_mass():
    rng = np.random.default_rng(1)
    masses = rng.uniform(1.0, 40.0, 4)
    c = rng.uniform(-0.5, 0.5, (4, 2))
    p = zmp_of_masses(masses, c, np.zeros_like(c), rng.uniform(0.2, 1.2, 4))
    np.testing.assert_allclose(p, masses @ c / masses.sum(), rtol=1e-12)


def test_zmp_batches_over_leading_axes_and_other_gravity():
    rng = np.random.default_rng(2)
    masses = rng.uniform(1.0, 40.0, 3)
    c = rng.uniform(-0.5, 0.5, (7, 3, 1))
    c_ddot = rng.uniform(-3.0, 3.0, (7, 3, 1))
    z = rng.uniform(0.1, 1.5, (7, 3))
    z_ddot = rng.uniform(-1.0, 1.0, (7, 3))
    g = 3.7
    p = zmp_of_masses(masses, c, c_ddot, z, z_ddot, g=g)
    assert p.shape == (7, 1)
    for k in range(7):
        np.testing.assert_allclose(
            _moment_residual(p[k], masses, c[k], c_ddot[k], z[k], z_ddot[k], g), 0.0,
            atol=1e-10)


def test_three_mass_zmp_row_equals_eq4():
    model = ThreeMassModel(m_stance=12.0, m_torso=47.0, m_swing=9.0,
                           z_stance=0.45, z_torso=1.1, z_swing=0.6)
    rng = np.random.default_rng(3)
    zmp_row = model.C[model.output_names.index("zmp")]
    for _ in range(20):
        x = rng.normal(size=9)
        expected = zmp_of_masses(model.masses, x[0::3, None], x[2::3, None], model.heights)
        np.testing.assert_allclose(zmp_row @ x, expected[0], rtol=1e-12, atol=1e-12)


def test_three_mass_position_rows_pick_the_legs():
    x = np.arange(1.0, 10.0)
    C = ThreeMassModel().C
    np.testing.assert_array_equal(C[:2] @ x, [x[0], x[6]])


@pytest.mark.parametrize("height", [0.5, 0.9375, 1.3])
def test_lipm_zmp_is_cart_table_output(height):
    model = LipmModel(com_height=height)
    rng = np.random.default_rng(4)
    for _ in range(10):
        x = rng.normal(size=3)
        np.testing.assert_allclose(model.C @ x, [x[0] - height / GRAVITY * x[2]], rtol=1e-12)
        single = zmp_of_masses(model.masses, x[None, :1], x[None, 2:], model.heights)
        np.testing.assert_allclose(model.C @ x, single, rtol=1e-12)
