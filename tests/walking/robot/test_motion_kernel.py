"""The compiled planned motion (``walking.robot.motion_kernel``) is the numpy one to the
last bit, and ``walking.robot.joint_control`` takes it only where it is."""

import numpy as np
import pytest

from walking.robot.joint_control import MOTION_STAGE, MotionSample, PlannedMotion
from walking.robot.rotations import quat_to_matrix, rot_z


def test_the_compiled_motion_is_the_numpy_one_bit_for_bit():
    pytest.importorskip("numba")
    if MOTION_STAGE.path() == "numpy":
        pytest.skip("this machine rounds small products otherwise: the numpy path runs")
    rng = np.random.default_rng(31)
    for n in range(200):
        compiled, reference = PlannedMotion(0.02), PlannedMotion(0.02)
        quat = rng.normal(size=4)
        for k in range(20):
            quat = quat + rng.normal(0.0, (1e-8, 0.05)[n % 2], 4)
            R = quat_to_matrix(quat) if k != 10 else rot_z(0.3)  # one without turning
            args = (rng.normal(size=3), R, rng.normal(size=23))
            got, expected = compiled.update(*args), reference._update(*args, None)
            for field in MotionSample.__dataclass_fields__:
                assert getattr(got, field).tobytes() == getattr(expected, field).tobytes()


def test_the_numpy_motion_runs_when_the_environment_says_so(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(MOTION_STAGE, "_chosen", {})
    assert MOTION_STAGE.path() == "numpy"
    sample = PlannedMotion(0.02).update(np.zeros(3), np.eye(3), np.zeros(4))
    np.testing.assert_array_equal(sample.qd, np.zeros(4))
