"""Tests of the reference follower that moves the LIPM baseline's legs."""

import numpy as np
import pytest

from walking.control.follower import ReferenceFollower

DT = 0.02


def _closed_loop(follower):
    """x+ = step(x, jerk(x, 0)) as a (3, 3) matrix, from the public API."""
    zero = np.zeros(follower.horizon)
    return np.column_stack([follower.step(e, np.asarray(follower.jerk(e, zero)))
                            for e in np.eye(3)])


def _sine_tracking_error(follower, steps=600, settle=300):
    offsets = DT * np.arange(1, follower.horizon + 1)

    def reference(t):
        return 0.1 * np.sin(2 * np.pi * 1.0 * t)  # 0.1 m at 1 Hz

    state, errors, peak = np.zeros(3), [], 0.0
    for k in range(steps):
        t = k * DT
        state = follower.step(state, np.asarray(follower.jerk(state, reference(t + offsets))))
        if k >= settle:
            peak = max(peak, np.abs(state).max())
            errors.append(state[0] - reference(t + DT))
    return np.max(np.abs(errors)), peak


def test_follows_a_sine_reference():
    error, peak = _sine_tracking_error(ReferenceFollower(DT))
    assert error < 0.02  # under 20 % of the amplitude once transients have died
    # after transients: position 0.1 m, velocity ~0.63 m/s, acceleration ~4 m/s^2
    assert peak < 10.0


def test_follows_a_sine_reference_closely():
    error, _ = _sine_tracking_error(ReferenceFollower(DT))
    assert error < 1e-3


def test_closed_loop_is_stable():
    follower = ReferenceFollower(DT)
    assert np.max(np.abs(np.linalg.eigvals(_closed_loop(follower)))) < 1.0
    state = np.array([0.1, -0.5, 2.0])
    initial = np.linalg.norm(state)
    zero = np.zeros(follower.horizon)
    for _ in range(600):
        state = follower.step(state, np.asarray(follower.jerk(state, zero)))
    assert np.linalg.norm(state) < 1e-4 * initial


@pytest.mark.xfail(strict=True, reason="the finite-horizon tracking law has no terminal "
                   "cost: jerk_weight=1e-3 gives closed-loop poles outside the unit circle")
def test_closed_loop_is_stable_for_a_heavier_jerk_weight():
    follower = ReferenceFollower(DT, jerk_weight=1e-3)
    assert np.max(np.abs(np.linalg.eigvals(_closed_loop(follower)))) < 1.0


def test_constant_reference_is_an_equilibrium_and_is_reached():
    follower = ReferenceFollower(DT)
    rest = np.array([0.3, 0.0, 0.0])
    target = np.full(follower.horizon, 0.3)
    np.testing.assert_allclose(follower.jerk(rest, target), 0.0, atol=1e-9)
    state = np.zeros(3)
    for _ in range(600):
        state = follower.step(state, np.asarray(follower.jerk(state, target)))
    np.testing.assert_allclose(state, rest, atol=1e-4)


def test_step_is_the_exact_triple_integrator():
    follower = ReferenceFollower(DT)
    x = np.array([0.1, 0.2, 0.3])
    u = 4.0
    expected = [x[0] + DT * x[1] + DT**2 / 2 * x[2] + DT**3 / 6 * u,
                x[1] + DT * x[2] + DT**2 / 2 * u, x[2] + DT * u]
    np.testing.assert_allclose(follower.step(x, np.asarray(u)), expected, rtol=1e-14)


def test_vectorized_over_masses_and_planes():
    follower = ReferenceFollower(DT)
    rng = np.random.default_rng(0)
    states = rng.normal(size=(2, 2, 3))
    refs = rng.normal(size=(2, 2, follower.horizon + 5))  # extra samples are ignored
    jerks = follower.jerk(states, refs)
    assert jerks.shape == (2, 2)
    nxt = follower.step(states, jerks)
    for i in range(2):
        for j in range(2):
            single = follower.jerk(states[i, j], refs[i, j])
            np.testing.assert_allclose(jerks[i, j], single, rtol=1e-12)
            np.testing.assert_allclose(nxt[i, j], follower.step(states[i, j], np.asarray(single)),
                                       rtol=1e-12)
