"""Tests of the three-mass model and the LIPM: discretization (eq. 6), matching, validation."""

import math

import numpy as np
import pytest
import scipy.linalg

from walking.exceptions import ModelDefinitionError
from walking.models import LipmModel, ThreeMassModel, discretize_zoh

MODELS = [ThreeMassModel(), LipmModel(), ThreeMassModel(m_swing=7.0, z_torso=1.0)]


def _zoh_by_expm(A, B, dt):
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * dt)
    return E[:n, :n], E[:n, n:]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__)
@pytest.mark.parametrize("dt", [0.001, 0.02, 0.1, 0.7])
def test_discretization_matches_matrix_exponential(model, dt):
    A_d, B_d = _zoh_by_expm(model.A, model.B, dt)
    d = model.discretize(dt)
    np.testing.assert_allclose(d.A_d, A_d, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(d.B_d, B_d, rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(d.C_d, model.C)
    assert d.dt == dt


def test_discrete_triple_integrator_has_the_textbook_form():
    dt = 0.02
    d = LipmModel().discretize(dt)
    np.testing.assert_allclose(d.A_d, [[1, dt, dt**2 / 2], [0, 1, dt], [0, 0, 1]], rtol=1e-14)
    np.testing.assert_allclose(d.B_d[:, 0], [dt**3 / 6, dt**2 / 2, dt], rtol=1e-14)


def test_model_shapes_and_names():
    tm, lipm = ThreeMassModel(), LipmModel()
    assert (tm.A.shape, tm.B.shape, tm.C.shape) == ((9, 9), (9, 3), (3, 9))
    assert (lipm.A.shape, lipm.B.shape, lipm.C.shape) == ((3, 3), (3, 1), (1, 3))
    assert tm.state_dim == 9 and tm.input_dim == 3 and lipm.state_dim == 3
    assert "zmp" in tm.output_names and lipm.output_names == ("zmp",)
    assert tm.mass_names[tm.torso_index] == "torso"
    np.testing.assert_array_equal(tm.masses, [15.0, 50.0, 15.0])
    np.testing.assert_array_equal(tm.heights, [0.5, 1.2, 0.5])
    assert tm.total_mass == 80.0


@pytest.mark.parametrize("dt", [0.0, -0.02, math.nan])
def test_discretize_rejects_non_positive_period(dt):
    A, B, C = LipmModel().A, LipmModel().B, LipmModel().C
    with pytest.raises(ModelDefinitionError):
        discretize_zoh(A, B, C, dt)


@pytest.mark.parametrize("A", [np.eye(2), np.array([[0.0, 1.0], [-1.0, 0.0]]),
                               np.array([[0.0, 1.0], [0.0, -0.5]])])
def test_discretize_rejects_non_nilpotent_state_matrix(A):
    with pytest.raises(ModelDefinitionError, match="nilpotent"):
        discretize_zoh(A, np.array([[0.0], [1.0]]), np.eye(2), 0.02)


def test_lipm_matching_gives_total_mass_and_weighted_height():
    masses, heights = np.array([15.0, 50.0, 15.0]), np.array([0.5, 1.2, 0.5])
    lipm = LipmModel.matching(masses, heights)
    assert lipm.mass == pytest.approx(80.0)
    assert lipm.com_height == pytest.approx((15 * 0.5 + 50 * 1.2 + 15 * 0.5) / 80)
    assert lipm.com_height == pytest.approx(0.9375)
    assert LipmModel.matching([2.0, 6.0], [1.0, 3.0], g=1.6).g == 1.6
    assert LipmModel.matching([2.0, 6.0], [1.0, 3.0]).com_height == pytest.approx(2.5)
    assert lipm.omega == pytest.approx(math.sqrt(9.81 / 0.9375))


@pytest.mark.parametrize("field", ["m_stance", "m_torso", "m_swing", "z_stance", "z_torso",
                                   "z_swing", "g"])
@pytest.mark.parametrize("value", [-1.0, 0.0, math.nan, math.inf])
def test_three_mass_rejects_bad_parameters(field, value):
    with pytest.raises(ModelDefinitionError, match=field):
        ThreeMassModel(**{field: value})
    with pytest.raises(ValueError):
        ThreeMassModel(**{field: value})


@pytest.mark.parametrize("field", ["mass", "com_height", "g"])
@pytest.mark.parametrize("value", [-0.5, 0.0, math.nan])
def test_lipm_rejects_bad_parameters(field, value):
    with pytest.raises(ModelDefinitionError, match=field):
        LipmModel(**{field: value})


def test_swap_legs_exchanges_the_leg_blocks():
    P = ThreeMassModel().swap_legs()
    x = np.arange(9.0)
    np.testing.assert_array_equal(P @ x, np.r_[x[6:9], x[3:6], x[0:3]])
    np.testing.assert_array_equal(P @ P, np.eye(9))
    np.testing.assert_array_equal(LipmModel().swap_legs(), np.eye(3))


def test_swapping_legs_commutes_with_the_dynamics():
    model = ThreeMassModel()
    d, P = model.discretize(0.02), model.swap_legs()
    np.testing.assert_allclose(P @ d.A_d @ P.T, d.A_d)
    np.testing.assert_allclose(P @ d.B_d, d.B_d @ P[::3, ::3])
