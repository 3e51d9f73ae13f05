"""The swing foot's landing correction: a quintic to the MPC's landing, at rest there."""

import numpy as np
import pytest

from walking.control.landing import _BASIS, _D1, _D2, _EXPONENTS, SwingCorrection, min_jerk
from walking.exceptions import ModelDefinitionError

STATE = np.array([[0.01, 0.2, -1.0], [0.0, -0.1, 0.5]])


def test_the_quintic_starts_from_the_state_and_lands_at_rest_on_the_target():
    T = 0.2
    free, basis = min_jerk(STATE, T, np.array([0.0, T, T + 0.1]))
    np.testing.assert_allclose(free[0], STATE, atol=1e-12)
    np.testing.assert_allclose(free[1:], 0.0, atol=1e-12)  # D = 0: lands on the plan
    np.testing.assert_allclose(basis[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(basis[1:], [[1.0, 0.0, 0.0]] * 2, atol=1e-12)


def test_velocity_and_acceleration_are_the_derivatives_of_the_position():
    T, h = 0.24, 1e-6
    t = np.linspace(0.01, 0.23, 12)
    free, basis = min_jerk(STATE, T, t)
    up, down = min_jerk(STATE, T, t + h), min_jerk(STATE, T, t - h)
    np.testing.assert_allclose((up[0][..., 0] - down[0][..., 0]) / (2 * h), free[..., 1],
                               atol=1e-6)
    np.testing.assert_allclose((up[1][:, 1] - down[1][:, 1]) / (2 * h), basis[:, 2],
                               rtol=1e-5, atol=1e-4)


def test_the_correction_is_carried_to_its_target():
    correction = SwingCorrection()
    correction.lift_off(3)
    correction.target = np.array([0.03, -0.01])
    remaining, dt = 0.24, 0.02
    while remaining > 1e-9:
        correction.advance(remaining, dt)
        remaining -= dt
    np.testing.assert_allclose(correction.state[:, 0], [0.03, -0.01], atol=1e-12)
    np.testing.assert_allclose(correction.state[:, 1:], 0.0, atol=1e-9)  # at rest


def test_a_landing_in_the_past_is_refused():
    with pytest.raises(ModelDefinitionError):
        min_jerk(STATE, 0.0, np.zeros(1))


def _stacked_min_jerk(state, duration, times):
    """min_jerk as first written: its three rows per plane by np.stack."""
    T, t = float(duration), np.asarray(times, dtype=float)
    s = np.clip(t / T, 0.0, 1.0)
    T2 = T**2
    columns = [(p0, v0 * T, 0.5 * a0 * T2, -10 * p0 - 6 * v0 * T - 1.5 * a0 * T2,
                15 * p0 + 8 * v0 * T + 1.5 * a0 * T2, -6 * p0 - 3 * v0 * T - 0.5 * a0 * T2)
               for p0, v0, a0 in np.asarray(state, dtype=float)[:, :3].tolist()]
    c = np.array(columns).T.copy()
    powers = s[:, None] ** _EXPONENTS
    d1 = np.zeros_like(powers)
    d1[:, 1:] = _D1 * powers[:, :-1] / T
    d2 = np.zeros_like(powers)
    d2[:, 2:] = _D2 * powers[:, :-2] / T2
    rest = t > T
    if rest.any():
        d1[rest], d2[rest] = 0.0, 0.0
    return (np.stack([powers @ c, d1 @ c, d2 @ c], axis=-1),
            np.stack([powers @ _BASIS, d1 @ _BASIS, d2 @ _BASIS], axis=-1))


@pytest.mark.parametrize("n", [1, 5, 81])
def test_min_jerk_is_the_stacked_one_bit_for_bit(n):
    rng = np.random.default_rng(n)
    for _ in range(200):
        state, T = rng.normal(size=(2, 3)), rng.uniform(0.001, 0.5)
        times = 0.02 * np.arange(n) if n > 1 else rng.uniform(0.0, 0.6, 1)
        for got, expected in zip(min_jerk(state, T, times), _stacked_min_jerk(state, T, times),
                                 strict=True):
            assert got.flags.c_contiguous and got.tobytes() == expected.tobytes()


@pytest.mark.parametrize("n", [1, 5, 81])
def test_positions_alone_are_those_with_the_derivatives_bit_for_bit(n):
    rng = np.random.default_rng(n)
    correction = SwingCorrection()
    for _ in range(200):
        state, T = rng.normal(size=(2, 3)), rng.uniform(0.001, 0.5)
        times = 0.02 * np.arange(n) if n > 1 else rng.uniform(0.0, 0.6, 1)
        free, basis = min_jerk(state, T, times)
        alone = min_jerk(state, T, times, derivatives=False)
        assert alone[0].tobytes() == free[..., :1].copy().tobytes()
        assert alone[1].tobytes() == basis[:, :1].copy().tobytes()
        correction.state, correction.target = state, rng.normal(size=2)
        for remaining in (T, 0.0):
            assert (correction.trajectory(remaining, times, derivatives=False).tobytes()
                    == correction.trajectory(remaining, times)[..., :1].copy().tobytes())
