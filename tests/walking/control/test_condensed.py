"""Tests of the condensed prediction (Sect. 6.1) and of move blocking."""

import numpy as np
import pytest

from walking.control.condensed import condense, move_blocks
from walking.exceptions import ModelDefinitionError
from walking.models import LipmModel, ThreeMassModel


def _simulate(d, x0, moves, blocks):
    """Step the discrete model with move ``blocks[j]`` held at sample j."""
    x, states, outputs = x0, [], []
    for b in blocks:
        x = d.A_d @ x + d.B_d @ moves[b]
        states.append(x)
        outputs.append(d.C_d @ x)
    return np.concatenate(states), np.concatenate(outputs)


@pytest.mark.parametrize("model", [ThreeMassModel(), LipmModel()], ids=lambda m: type(m).__name__)
@pytest.mark.parametrize(("horizon", "moves"), [(12, 5), (9, 9), (10, 1), (80, 20)])
def test_prediction_reproduces_step_by_step_simulation(model, horizon, moves):
    d = model.discretize(0.02)
    pred = condense(d, horizon, moves)
    rng = np.random.default_rng(horizon * 31 + moves)
    x0 = rng.normal(size=model.state_dim)
    z = rng.normal(scale=5.0, size=(moves, model.input_dim))
    states, outputs = _simulate(d, x0, z, move_blocks(horizon, moves))
    p = len(model.output_names)
    assert pred.Psi.shape == (horizon * p, model.state_dim)
    assert pred.Theta.shape == (horizon * p, moves * model.input_dim)
    np.testing.assert_allclose(pred.Psi @ x0 + pred.Theta @ z.ravel(), outputs,
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(pred.Phi @ x0 + pred.Gamma @ z.ravel(), states,
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(pred.blocks, move_blocks(horizon, moves))


def test_output_rows_select_one_output_over_the_horizon():
    model = ThreeMassModel()
    d = model.discretize(0.02)
    pred = condense(d, 6, 3)
    x0 = np.random.default_rng(0).normal(size=9)
    zmp = model.output_names.index("zmp")
    free = pred.Psi[pred.output_rows(zmp, 3)] @ x0
    expected = [d.C_d[zmp] @ np.linalg.matrix_power(d.A_d, j) @ x0 for j in range(1, 7)]
    np.testing.assert_allclose(free, expected, rtol=1e-12)


@pytest.mark.parametrize(("horizon", "moves"), [(80, 20), (10, 3), (7, 7), (5, 1), (23, 6)])
def test_move_blocks_spread_moves_evenly(horizon, moves):
    blocks = move_blocks(horizon, moves)
    assert blocks.shape == (horizon,)
    assert blocks[0] == 0 and blocks[-1] == moves - 1
    assert np.all(np.diff(blocks) >= 0) and np.all(np.diff(blocks) <= 1)
    sizes = np.bincount(blocks, minlength=moves)
    assert sizes.sum() == horizon
    assert set(sizes) <= {horizon // moves, -(-horizon // moves)}


def test_move_blocks_known_values():
    np.testing.assert_array_equal(move_blocks(10, 3), [0, 0, 0, 0, 1, 1, 1, 2, 2, 2])
    np.testing.assert_array_equal(np.bincount(move_blocks(80, 20)), np.full(20, 4))
    np.testing.assert_array_equal(move_blocks(4, 4), [0, 1, 2, 3])


@pytest.mark.parametrize(("horizon", "moves"), [(10, 11), (10, 0), (10, -1), (0, 0)])
def test_move_blocks_rejects_bad_counts(horizon, moves):
    with pytest.raises(ModelDefinitionError):
        move_blocks(horizon, moves)
    with pytest.raises(ModelDefinitionError):
        condense(LipmModel().discretize(0.02), horizon, moves)
