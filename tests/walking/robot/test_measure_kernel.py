"""The compiled measurement (``walking.robot.measure_kernel``) is the numpy one to the
last bit, and ``walking.robot.frames`` takes it only where it is."""

import numpy as np
import pytest

from walking.robot.frames import MEASURE_STAGE, measure, numpy_measure
from walking.robot.kinematics import _LAST_FK, leg_fk, standing_pose
from walking.robot.mass_map import MassMap
from walking.robot.rotations import quat_to_matrix

from .test_frames import GEOMETRY, KIN  # COMAN, and figures of its build

MAPS = (MassMap.three_mass(GEOMETRY), MassMap.lipm(GEOMETRY, np.array([0.019, 0.0])))
FIELDS = ("waist", "waist_yaw", "waist_rotation", "ankles", "foot_yaws", "masses", "zmp")


def _random_measurement(rng, n):
    """Joints about the standing pose, any attitude, feet loaded or in the air."""
    stand = standing_pose(KIN)
    forces = rng.normal(0.0, 40.0, (2, 3))
    forces[:, 2] = rng.uniform(-400.0, 30.0, 2)
    planned_ankle = rng.uniform(-3.0, 3.0, 3)
    planned_ankle.setflags(write=False)  # as the rig's planned support is
    return (stand + rng.normal(0.0, 0.25, stand.shape), quat_to_matrix(rng.normal(0.0, 1.0, 4)),
            forces, rng.normal(0.0, 4.0, (2, 3)), n % 2, planned_ankle,
            float(rng.uniform(-np.pi, np.pi)))


def test_the_compiled_measurement_is_the_numpy_one_bit_for_bit():
    pytest.importorskip("numba")
    if MEASURE_STAGE.path(KIN, MAPS[0]) == "numpy":
        pytest.skip("this machine rounds small products otherwise: the numpy path runs")
    rng = np.random.default_rng(23)
    zmps = set()
    for n in range(1500):
        mass_map, args = MAPS[n % 2], _random_measurement(rng, n)
        threshold = (None, 50.0)[n % 3 == 0]
        expected = numpy_measure(KIN, mass_map, *args, threshold=threshold)
        got = measure(KIN, mass_map, *args, threshold=threshold)
        for field in FIELDS:
            assert (np.asarray(getattr(got, field)).tobytes()
                    == np.asarray(getattr(expected, field)).tobytes()), field
        assert got.frame.yaw == expected.frame.yaw
        zmps.add(bool(np.isnan(got.zmp).any()))
    assert zmps == {True, False}  # feet loaded, and both in the air


def test_the_stabilizers_get_the_measurements_forward_kinematics():
    """The compiled measurement keeps its legs' FK as leg_fk's answer (which the
    stabilizers ask for next), equal to leg_fk's own to the last bit."""
    pytest.importorskip("numba")
    if MEASURE_STAGE.path(KIN, MAPS[0]) == "numpy":
        pytest.skip("the numpy path runs here")
    args = _random_measurement(np.random.default_rng(5), 0)
    q = args[0]
    _LAST_FK.clear()
    own = [tuple(a.copy() for a in leg_fk(leg, q[leg.indices])) for leg in KIN.legs]
    _LAST_FK.clear()
    measure(KIN, MAPS[0], *args)
    for leg, (ankle, R_foot) in zip(KIN.legs, own, strict=True):
        kept = _LAST_FK[id(leg)][2]
        assert kept[0].tobytes() == ankle.tobytes() and kept[1].tobytes() == R_foot.tobytes()


def test_the_numpy_measurement_runs_when_the_environment_says_so(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(MEASURE_STAGE, "_chosen", {})
    assert MEASURE_STAGE.path(KIN, MAPS[0]) == "numpy"


def test_a_measurement_kernel_that_rounds_otherwise_is_not_used(monkeypatch):
    pytest.importorskip("numba")
    from walking.robot import measure_kernel
    kernel = measure_kernel.masses_zmp_kernel

    def off_by_a_bit(*args):
        masses, zmp = kernel(*args)
        masses = masses.copy()
        masses[1, 0] = np.nextafter(masses[1, 0], np.inf)
        return masses, zmp

    monkeypatch.setattr(measure_kernel, "masses_zmp_kernel", off_by_a_bit)
    monkeypatch.setattr(MEASURE_STAGE, "_chosen", {})
    monkeypatch.setattr(MEASURE_STAGE, "_checked", {})
    monkeypatch.delenv("TMH_COMPILED", raising=False)
    assert MEASURE_STAGE.path(KIN, MAPS[0]) == "numpy"
