"""min_jerk's coefficients on floats give bit for bit what they gave on arrays."""

import numpy as np

from walking.control.landing import min_jerk


def _plain_min_jerk(state, duration, times):
    """min_jerk as it was: every coefficient an array operation."""
    T = float(duration)
    t = np.asarray(times, dtype=float)
    s = np.clip(t / T, 0.0, 1.0)
    p0, v0, a0 = (np.asarray(state, dtype=float)[:, k] for k in range(3))
    c = np.stack([p0, v0 * T, 0.5 * a0 * T**2,
                  -10 * p0 - 6 * v0 * T - 1.5 * a0 * T**2,
                  15 * p0 + 8 * v0 * T + 1.5 * a0 * T**2,
                  -6 * p0 - 3 * v0 * T - 0.5 * a0 * T**2])
    b = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
    powers = s[:, None] ** np.arange(6)
    k = np.arange(6)
    d1 = np.zeros_like(powers)
    d1[:, 1:] = k[1:] * powers[:, :-1] / T
    d2 = np.zeros_like(powers)
    d2[:, 2:] = k[2:] * (k[2:] - 1) * powers[:, :-2] / T**2
    rest = t > T
    d1[rest], d2[rest] = 0.0, 0.0
    return (np.stack([powers @ c, d1 @ c, d2 @ c], axis=-1),
            np.stack([powers @ b, d1 @ b, d2 @ b], axis=-1))


def test_min_jerk_equals_the_array_computation_bit_for_bit():
    rng = np.random.default_rng(0)
    for _ in range(1000):
        state = rng.normal(0.0, [0.01, 0.1, 1.0], (2, 3))
        duration = rng.uniform(0.01, 0.5)
        times = np.sort(rng.uniform(0.0, 0.8, rng.integers(1, 90)))  # some past landing
        (free, basis), (plain_free, plain_basis) = (
            min_jerk(state, duration, times), _plain_min_jerk(state, duration, times))
        assert free.tobytes() == plain_free.tobytes()
        assert basis.tobytes() == plain_basis.tobytes()
