"""The interface both models share (``LinearModel``) and the exact zero-order-hold
discretization of eq. (6) (``discretize_zoh``)."""

import math

import numpy as np
import pytest
import scipy.linalg

from walking.exceptions import ModelDefinitionError
from walking.models import LipmModel, ThreeMassModel, discretize_zoh
from walking.models.linear_model import by_stance, left_torso_right_jerks, triple_integrators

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


def test_model_shapes_and_names():
    tm, lipm = ThreeMassModel(), LipmModel()
    assert (tm.A.shape, tm.B.shape, tm.C.shape) == ((9, 9), (9, 3), (3, 9))
    assert (lipm.A.shape, lipm.B.shape, lipm.C.shape) == ((3, 3), (3, 1), (1, 3))
    assert tm.state_dim == 9 and tm.input_dim == 3 and lipm.state_dim == 3
    assert "zmp" in tm.output_names and lipm.output_names == ("zmp",)
    assert tm.mass_names[tm.torso_index] == "torso"


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__)
def test_every_model_keeps_the_protocol_consistent(model):
    """Three states and one jerk per mass; a row of C per output, one of them the ZMP;
    masses and heights per named mass; the leg indices name real masses."""
    n = len(model.mass_names)
    assert model.state_dim == 3 * n and model.input_dim == n
    assert model.A.shape == (3 * n, 3 * n) and model.B.shape == (3 * n, n)
    assert model.C.shape == (len(model.output_names), 3 * n)
    assert "zmp" in model.output_names
    assert model.masses.shape == model.heights.shape == (n,)
    assert 0 <= model.torso_index < n
    if model.leg_indices is not None:
        assert all(0 <= k < n and k != model.torso_index for k in model.leg_indices)
    A, B = triple_integrators(n)
    np.testing.assert_array_equal(model.A, A)
    np.testing.assert_array_equal(model.B, B)


def test_triple_integrators_drive_each_acceleration_by_its_own_jerk():
    A, B = triple_integrators(2)
    x = np.arange(1.0, 7.0)  # [c, c', c''] per mass
    np.testing.assert_array_equal(A @ x, [2.0, 3.0, 0.0, 5.0, 6.0, 0.0])
    np.testing.assert_array_equal(B @ np.array([7.0, 8.0]), [0, 0, 7.0, 0, 0, 8.0])
    assert not np.linalg.matrix_power(A, 3).any()  # nilpotent: the ZOH series ends


def test_discretize_zoh_of_a_double_integrator_is_exact():
    """Not only the models' chains: any nilpotent A, several inputs."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0, 1.0], [1.0, 0.0]])  # an acceleration and a velocity input
    dt = 0.3
    d = discretize_zoh(A, B, np.eye(2), dt)
    np.testing.assert_allclose(d.A_d, [[1.0, dt], [0.0, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(d.B_d, [[dt**2 / 2, dt], [dt, 0.0]], rtol=1e-15)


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


def test_by_stance_swaps_for_a_right_stance_and_is_its_own_inverse():
    assert by_stance(0, "l", "r") == ("l", "r")
    assert by_stance(1, "l", "r") == ("r", "l")
    for stance in (0, 1):
        assert by_stance(stance, *by_stance(stance, "a", "b")) == ("a", "b")


def test_left_torso_right_jerks_put_each_leg_on_its_side():
    first = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])  # (plane, stance/torso/swing)
    model = ThreeMassModel()
    np.testing.assert_array_equal(left_torso_right_jerks(model, first, 0), first)
    np.testing.assert_array_equal(left_torso_right_jerks(model, first, 1), first[:, ::-1])
    lipm = LipmModel()
    np.testing.assert_array_equal(left_torso_right_jerks(lipm, first[:, :1], 1),
                                  [[0.0, 1.0, 0.0], [0.0, 4.0, 0.0]])
