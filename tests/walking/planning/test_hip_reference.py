"""Tests of the LIPM hip reference, eq. (3)."""

import math

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.hip_reference import lipm_hip_segment, lipm_hip_velocity, omega_of

T0, TF = 0.2, 0.9
OMEGA = omega_of(0.8)


def _cases():
    rng = np.random.default_rng(3)
    yield 0.1, 0.0, 0.25
    for _ in range(3):
        yield tuple(rng.uniform(-0.3, 0.3, size=(3, 2)))


def test_omega_of():
    np.testing.assert_allclose(omega_of(0.5, g=9.81), math.sqrt(9.81 / 0.5))
    with pytest.raises(ModelDefinitionError):
        omega_of(0.0)


@pytest.mark.parametrize(("p_st", "p_h0", "p_hf"), list(_cases()))
def test_boundary_conditions_and_shape(p_st, p_h0, p_hf):
    t = np.linspace(T0, TF, 11)
    p = lipm_hip_segment(t, T0, TF, p_st, p_h0, p_hf, OMEGA)
    assert p.shape == t.shape + np.shape(p_st)
    np.testing.assert_allclose(p[0], p_h0, atol=1e-12)
    np.testing.assert_allclose(p[-1], p_hf, atol=1e-12)


@pytest.mark.parametrize(("p_st", "p_h0", "p_hf"), list(_cases()))
def test_satisfies_the_lipm_ode(p_st, p_h0, p_hf):
    h = 1e-4
    t = np.linspace(T0 + h, TF - h, 25)
    p = lipm_hip_segment(t, T0, TF, p_st, p_h0, p_hf, OMEGA)
    before = lipm_hip_segment(t - h, T0, TF, p_st, p_h0, p_hf, OMEGA)
    after = lipm_hip_segment(t + h, T0, TF, p_st, p_h0, p_hf, OMEGA)
    acceleration = (after - 2 * p + before) / h**2
    np.testing.assert_allclose(acceleration, OMEGA**2 * (p - np.asarray(p_st)), atol=1e-5)


@pytest.mark.parametrize(("p_st", "p_h0", "p_hf"), list(_cases()))
def test_velocity_matches_finite_difference(p_st, p_h0, p_hf):
    h = 1e-6
    t = np.linspace(T0, TF, 25)
    difference = (
        lipm_hip_segment(t + h, T0, TF, p_st, p_h0, p_hf, OMEGA)
        - lipm_hip_segment(t - h, T0, TF, p_st, p_h0, p_hf, OMEGA)
    ) / (2 * h)
    np.testing.assert_allclose(lipm_hip_velocity(t, T0, TF, p_st, p_h0, p_hf, OMEGA), difference,
                               atol=1e-7)


def test_scalar_time():
    assert np.shape(lipm_hip_segment(0.5, T0, TF, 0.0, -0.1, 0.1, OMEGA)) == ()
    assert np.shape(
        lipm_hip_velocity(0.5, T0, TF, (0.0, 0.0), (-0.1, 0.0), (0.1, 0.0), OMEGA)) == (2,)


def test_symmetric_step_passes_over_the_support_at_mid_time():
    t_mid = 0.5 * (T0 + TF)
    np.testing.assert_allclose(lipm_hip_segment(t_mid, T0, TF, 0.0, -0.1, 0.1, OMEGA), 0.0,
                               atol=1e-12)


@pytest.mark.parametrize(("t0", "tf", "omega"),
                         [(0.5, 0.5, OMEGA), (0.5, 0.2, OMEGA), (0.0, 1.0, 0.0)])
def test_bad_arguments_raise(t0, tf, omega):
    with pytest.raises(ModelDefinitionError):
        lipm_hip_segment([0.1], t0, tf, 0.0, 0.0, 0.0, omega)
