"""Tests of the three-mass model plant: integration, pushes, noise, validation, falls."""

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.models import ThreeMassModel, zmp_of_masses
from walking.sim.model_plant import FallCriterion, ModelPlant, Push

DT = 0.02
START = np.array([[0.0, 0.1], [0.05, 0.0], [0.1, -0.1]])  # left, torso, right (x, y)


def test_stays_at_rest_without_jerks_or_pushes():
    plant = ModelPlant(ThreeMassModel())
    obs = plant.reset(START)
    for _ in range(50):
        obs = plant.step(np.zeros((3, 2)), DT)
    assert obs.time == pytest.approx(50 * DT)
    np.testing.assert_array_equal(obs.true_positions, START)
    np.testing.assert_array_equal(obs.true_velocities, 0.0)
    np.testing.assert_array_equal(obs.true_accelerations, 0.0)
    masses = ThreeMassModel().masses
    np.testing.assert_allclose(obs.true_zmp, masses @ START / masses.sum(), atol=1e-15)
    np.testing.assert_array_equal(obs.measured, np.column_stack([START.T, obs.true_zmp]))


def test_constant_jerk_is_integrated_exactly():
    plant = ModelPlant(ThreeMassModel(), physics_dt=0.003)
    plant.reset(START)
    jerks = np.array([[1.0, -2.0], [3.0, 0.5], [-4.0, 0.0]])
    for _ in range(10):
        obs = plant.step(jerks, DT)
    t = 10 * DT
    np.testing.assert_allclose(obs.true_positions, START + jerks * t**3 / 6, rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(obs.true_velocities, jerks * t**2 / 2, rtol=1e-12)
    np.testing.assert_allclose(obs.true_accelerations, jerks * t, rtol=1e-12)
    model = ThreeMassModel()
    expected = zmp_of_masses(model.masses, obs.true_positions, obs.true_accelerations,
                             model.heights)
    np.testing.assert_allclose(obs.true_zmp, expected, rtol=1e-12)


def test_push_changes_torso_velocity_by_impulse_over_mass_during_its_window():
    model = ThreeMassModel()
    force = np.array([120.0, -80.0])
    push = Push(start_s=0.1, duration_s=0.1, force_n=tuple(force))
    plant = ModelPlant(model, pushes=(push,))
    plant.reset(START)
    velocities, forces, times = [], [], []
    for _ in range(20):
        obs = plant.step(np.zeros((3, 2)), DT)
        velocities.append(obs.true_velocities.copy())
        forces.append(obs.force)
        times.append(obs.time)
    velocities, times = np.array(velocities), np.array(times)
    step_error = np.abs(force) * plant.physics_dt / model.m_torso  # one physics step
    before, after = times <= 0.1 - 1e-9, times >= 0.2 + 1e-9
    np.testing.assert_array_equal(velocities[before], 0.0)
    expected = force * push.duration_s / model.m_torso
    for v in velocities[after]:
        np.testing.assert_allclose(v[1], expected, atol=step_error.max() + 1e-12)
        np.testing.assert_array_equal(v[[0, 2]], 0.0)  # the legs are not pushed
    assert np.all(np.abs(velocities[after][:, 1] - velocities[after][-1, 1]) < 1e-12)
    during = (times > 0.1 + 1e-9) & (times < 0.2 - 1e-9)
    assert np.all(np.abs(velocities[during][:, 1, 0]) < np.abs(expected[0]))
    assert np.all(np.abs(velocities[during][:, 1, 0]) > 0)
    forces = np.array(forces)
    np.testing.assert_array_equal(forces[during], np.broadcast_to(force, (during.sum(), 2)))
    np.testing.assert_array_equal(forces[after], 0.0)
    assert push.force_at(0.0999).tolist() == [0.0, 0.0]
    assert push.force_at(0.1).tolist() == force.tolist()
    assert push.force_at(0.2).tolist() == [0.0, 0.0]


def test_push_shifts_the_zmp_through_the_torso_acceleration():
    model = ThreeMassModel()
    plant = ModelPlant(model, pushes=(Push(0.0, 1.0, (100.0, 0.0)),))
    obs = plant.reset(np.zeros((3, 2)))
    obs = plant.step(np.zeros((3, 2)), DT)
    np.testing.assert_allclose(obs.true_accelerations[1], [100.0 / model.m_torso, 0.0])
    shift = -model.m_torso * model.z_torso * (100.0 / model.m_torso) / (model.total_mass * 9.81)
    np.testing.assert_allclose(obs.true_zmp[0] - model.masses @ obs.true_positions[:, 0]
                               / model.total_mass, shift, rtol=1e-9)


def _noise(plant, steps=400):
    obs = plant.reset(START)
    samples = []
    for _ in range(steps):
        obs = plant.step(np.zeros((3, 2)), DT)
        truth = np.column_stack([obs.true_positions.T, obs.true_zmp])
        samples.append(obs.measured - truth)
    return np.array(samples)


def test_noise_has_the_requested_std_and_is_reproducible():
    plant = ModelPlant(ThreeMassModel(), noise_std=0.01, noise_clip=0.05, seed=7)
    noise = _noise(plant)
    assert noise.shape == (400, 2, 4)
    assert noise.std() == pytest.approx(0.01, rel=0.05)
    assert abs(noise.mean()) < 1e-3
    np.testing.assert_array_equal(_noise(plant), noise)  # reset reseeds
    other = _noise(ModelPlant(ThreeMassModel(), noise_std=0.01, seed=8))
    assert not np.array_equal(other, noise)


def test_noise_is_clipped():
    plant = ModelPlant(ThreeMassModel(), noise_std=0.1, noise_clip=0.05, seed=1)
    noise = _noise(plant)
    assert np.abs(noise).max() <= 0.05 + 1e-15
    assert np.mean(np.isclose(np.abs(noise), 0.05)) > 0.5  # P(|N(0, 0.1)| > 0.05) = 0.62


@pytest.mark.parametrize("kwargs", [dict(m_swing=14.0), dict(m_stance=20.0),
                                    dict(z_swing=0.6), dict(z_stance=0.4)])
def test_unequal_legs_are_rejected(kwargs):
    with pytest.raises(ModelDefinitionError):
        ModelPlant(ThreeMassModel(**kwargs))


@pytest.mark.parametrize("physics_dt", [0.0, -0.001])
def test_non_positive_physics_step_is_rejected(physics_dt):
    with pytest.raises(ModelDefinitionError):
        ModelPlant(ThreeMassModel(), physics_dt=physics_dt)


def test_fall_criterion_reasons():
    fall = FallCriterion(zmp_margin_m=0.02, capture_margin_m=0.2)
    assert fall.reason(0.0, 0.0, pushed=False) is None
    assert fall.reason(0.02, 0.2, pushed=False) is None  # margins themselves are allowed
    assert "ZMP" in fall.reason(0.03, 0.0, pushed=False)
    assert fall.reason(0.03, 0.0, pushed=True) is None  # the ZMP may leave during a push
    assert "capture point" in fall.reason(0.0, 0.25, pushed=True)
    assert "capture point" in fall.reason(0.0, 0.25, pushed=False)
    assert "ZMP" in fall.reason(0.5, 0.5, pushed=False)
    assert "0.030" in fall.reason(0.03, 0.0, pushed=False)
    default = FallCriterion()
    assert default.zmp_margin_m == 0.02 and default.capture_margin_m == 0.2
