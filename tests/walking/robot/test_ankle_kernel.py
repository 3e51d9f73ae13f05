"""The compiled foot damping (``walking.robot.ankle_kernel``) is the numpy one to the
last bit, and ``walking.robot.ankle_compliance`` takes it only where it is."""

import numpy as np
import pytest

from walking.robot.ankle_compliance import (
    FOOT_DAMPING_STAGE,
    AnkleCompliance,
    ComplianceGains,
    numpy_planned_points,
    planned_points,
)


def test_the_compiled_foot_damping_is_the_numpy_one_bit_for_bit():
    pytest.importorskip("numba")
    if FOOT_DAMPING_STAGE.path() == "numpy":
        pytest.skip("the numpy path runs here")
    rng = np.random.default_rng(43)
    for n in range(100):
        gains = ComplianceGains(max_rad=(0.1, 0.01)[n % 2])
        compiled, reference = AnkleCompliance(gains, 0.025), AnkleCompliance(gains, 0.025)
        for _ in range(30):
            args = (rng.normal(0.0, 0.3, (2, 3)), rng.normal(0.0, 0.3, (2, 3)),
                    rng.uniform(-3.0, 3.0, 2), rng.normal(0.0, 0.04, (2, 2)))
            points = planned_points(*args)
            assert points.tobytes() == numpy_planned_points(*args).tobytes()
            forces = rng.normal(0.0, 30.0, (2, 3))
            forces[:, 2] = rng.uniform(-250.0, 10.0, 2)
            torques = rng.normal(0.0, 5.0, (2, 3))
            got = compiled.update(forces, torques, points, 0.02)
            assert got.tobytes() == reference._numpy_update(forces, torques, points,
                                                            0.02).tobytes()
        assert np.abs(compiled.offsets).max() <= gains.max_rad


def test_the_numpy_foot_damping_runs_when_the_environment_says_so(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(FOOT_DAMPING_STAGE, "_chosen", {})
    assert FOOT_DAMPING_STAGE.path() == "numpy"
