"""The compiled landing quintic (``walking.control.landing_kernel``) is the numpy one to
the last bit, and ``walking.control.landing`` takes it only where it is."""

import numpy as np
import pytest

from walking.control.landing import QUINTIC_STAGE, min_jerk, numpy_min_jerk


def test_the_compiled_quintic_is_the_numpy_one_bit_for_bit():
    pytest.importorskip("numba")
    if QUINTIC_STAGE.path() == "numpy":
        pytest.skip("this machine rounds small products otherwise: the numpy path runs")
    rng = np.random.default_rng(41)
    for n in range(1500):
        size = (1, 5, 41, 1 + n % 90)[n % 4]  # a step, a period's targets, a horizon
        scale = 10.0 ** rng.uniform(-4, 1)
        state = rng.normal(0.0, scale, (2, 3)) * (1.0, 10.0, 100.0)
        duration = float(rng.uniform(0.005, 1.0))
        times = (np.sort(rng.uniform(0.0, 1.2, size)) if n % 3
                 else 0.02 * np.arange(size) + rng.uniform(0.0, 0.02))
        for derivatives in (True, False):
            got = min_jerk(state, duration, times, derivatives)
            expected = numpy_min_jerk(state, duration, times, derivatives)
            for g, e in zip(got, expected, strict=True):
                assert g.shape == e.shape
                assert g.tobytes() == e.tobytes()


def test_the_numpy_quintic_runs_when_the_environment_says_so(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(QUINTIC_STAGE, "_chosen", {})
    assert QUINTIC_STAGE.path() == "numpy"
    free, basis = min_jerk(np.zeros((2, 3)), 0.5, np.array([0.25, 0.5, 0.75]))
    np.testing.assert_array_equal(free, np.zeros((3, 2, 3)))
    np.testing.assert_allclose(basis[:, 0], [0.5, 1.0, 1.0])
