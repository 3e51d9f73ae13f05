"""The compiled period targets (``walking.robot.command_kernel``) are the numpy ones to
the last bit, and ``walking.robot.command`` takes them only where they are."""

import numpy as np
import pytest

from harness.config.files import load_experiment
from harness.run.humanoid_setup import build_setup
from walking.robot.command import COMMAND_STAGE, numpy_pose_targets
from walking.robot.command_kernel import command_kernel

ROOT = __import__("pathlib").Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def mass_maps():
    maps = []
    for model in ("three_mass", "lipm"):
        exp, _ = load_experiment(ROOT / "experiments/walk_forward.toml", [f"model={model}"])
        maps.append(build_setup(exp).mass_map)
    return maps


def test_the_compiled_targets_are_the_numpy_ones_bit_for_bit(mass_maps):
    pytest.importorskip("numba")
    rng = np.random.default_rng(47)
    for mass_map in mass_maps:
        if COMMAND_STAGE.path(mass_map) == "numpy":
            pytest.skip("this machine rounds otherwise: the numpy path runs")
        table = COMMAND_STAGE(mass_map)[1]
        for n in range(1000):
            k = 1 + n % 6
            tau = 0.02 * np.arange(1, k + 1) / k
            yaws = rng.uniform(-4.0, 4.0, (k, 2))
            args = (rng.normal(size=2), rng.normal(size=(2, 3)), rng.normal(0.0, 50.0, 2),
                    np.array([tau, tau**2, tau**3]), rng.normal(size=(k, 2, 3)),
                    rng.normal(0.0, 0.02, (k, 2, 2)), yaws)
            expected = numpy_pose_targets(mass_map, *args)
            got = command_kernel(*args, table)
            for e, g in zip(expected, got, strict=True):
                assert e.shape == g.shape and e.tobytes() == g.tobytes()


def test_the_numpy_targets_run_when_the_environment_says_so(monkeypatch, mass_maps):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(COMMAND_STAGE, "_chosen", {})
    assert COMMAND_STAGE.path(mass_maps[0]) == "numpy"
