"""Tests of the steady-state Kalman estimator (Sect. 7.1.2) on the three-mass model."""

import numpy as np
import pytest

from walking.control.estimator import EstimatorSettings, KalmanEstimator
from walking.exceptions import StateError
from walking.models import LipmModel, ThreeMassModel

DT = 0.02


def _measurement_matrix(model):
    """Every mass position, then the ZMP (what the framework measures)."""
    positions = np.kron(np.eye(len(model.mass_names)), [1.0, 0.0, 0.0])
    return np.vstack([positions, model.C[model.output_names.index("zmp")]])


def test_estimate_beats_raw_measurements():
    model = ThreeMassModel()
    d = model.discretize(DT)
    C = _measurement_matrix(model)
    settings = EstimatorSettings(measurement_std=0.02, jerk_std=0.5)
    rng = np.random.default_rng(42)
    x = np.zeros((2, 9))
    estimator = KalmanEstimator(d, C, settings, x.copy())
    position_errors, noise = [], []
    for k in range(600):
        u = 2.0 * np.sin(0.05 * k + np.arange(6).reshape(2, 3))  # known commanded jerks
        w = rng.normal(0.0, settings.jerk_std, (2, 3))  # unknown jerk disturbance
        x = x @ d.A_d.T + (u + w) @ d.B_d.T
        v = rng.normal(0.0, settings.measurement_std, (2, 4))
        y = x @ C.T + v
        estimator.predict(u)
        estimate = estimator.correct(y)
        if k >= 100:
            position_errors.append(estimate[:, 0::3] - x[:, 0::3])
            noise.append(v[:, :3])
    error_rms = np.sqrt(np.mean(np.square(position_errors)))
    noise_rms = np.sqrt(np.mean(np.square(noise)))
    assert noise_rms == pytest.approx(settings.measurement_std, rel=0.1)
    assert error_rms < 0.6 * noise_rms


def test_gain_is_finite_and_shaped():
    model = ThreeMassModel()
    C = _measurement_matrix(model)
    estimator = KalmanEstimator(model.discretize(DT), C, EstimatorSettings(), np.zeros((2, 9)))
    assert estimator.gain.shape == (9, 4)
    assert np.all(np.isfinite(estimator.gain))
    # The error dynamics (I - K C) A of the steady-state filter are stable.
    A = model.discretize(DT).A_d
    closed = (np.eye(9) - estimator.gain @ C) @ A
    assert np.max(np.abs(np.linalg.eigvals(closed))) < 1.0


def test_predict_propagates_the_model():
    model = LipmModel()
    d = model.discretize(DT)
    x0 = np.array([[0.1, 0.2, 0.3], [-0.1, 0.0, 1.0]])
    estimator = KalmanEstimator(d, _measurement_matrix(model), EstimatorSettings(), x0)
    u = np.array([[2.0], [-1.0]])
    np.testing.assert_allclose(estimator.predict(u), x0 @ d.A_d.T + u @ d.B_d.T, rtol=1e-14)


def test_correct_moves_towards_measurement_and_rejects_bad_shapes():
    model = ThreeMassModel()
    C = _measurement_matrix(model)
    estimator = KalmanEstimator(model.discretize(DT), C, EstimatorSettings(), np.zeros((2, 9)))
    y = np.zeros((2, 4))
    y[0, 1] = 0.05  # torso measured 5 cm ahead in x
    estimate = estimator.correct(y)
    assert 0.0 < estimate[0, 3] < 0.05
    np.testing.assert_allclose(estimate[1], 0.0, atol=1e-15)
    for bad in (np.zeros((2, 3)), np.zeros(4), np.full((2, 4), np.nan)):
        with pytest.raises(StateError):
            estimator.correct(bad)


def test_permute_swaps_leg_blocks():
    model = ThreeMassModel()
    x0 = np.arange(18.0).reshape(2, 9)
    estimator = KalmanEstimator(model.discretize(DT), _measurement_matrix(model),
                                EstimatorSettings(), x0)
    estimator.permute(model.swap_legs())
    np.testing.assert_array_equal(estimator.state[:, 0:3], x0[:, 6:9])
    np.testing.assert_array_equal(estimator.state[:, 3:6], x0[:, 3:6])
    np.testing.assert_array_equal(estimator.state[:, 6:9], x0[:, 0:3])
