"""The compiled IK stage (``walking.robot.ik_kernel``) is the numpy path to the last bit,
and ``walking.robot.ik`` takes it only where it is."""

import numpy as np
import pytest

from walking.robot import ik
from walking.robot.command import PoseTargets
from walking.robot.description import load_description
from walking.robot.ik import ik_path, joint_targets_of, numpy_joint_targets_of
from walking.robot.kinematics import kinematics, leg_fk, standing_pose
from walking.robot.rotations import rot_z

KIN = kinematics(load_description())  # COMAN


def _sets(rng, sizes, spread):
    """Sets of targets about the standing pose, each with its waist tilt."""
    stand = standing_pose(KIN)
    feet = np.stack([leg_fk(leg, stand[leg.indices])[0] for leg in KIN.legs])
    sets = []
    for k in sizes:
        yaw = rng.uniform(-np.pi, np.pi) + rng.normal(0.0, 0.05, k)
        waist = rng.uniform(-2.0, 2.0, 3) + rng.normal(0.0, 0.01, (k, 3))
        ankles = np.array([w + feet @ rot_z(a).T for w, a in zip(waist, yaw, strict=True)])
        ankles += rng.normal(0.0, spread, ankles.shape)
        targets = PoseTargets(np.arange(k) * 0.004, waist, yaw, ankles,
                              yaw[:, None] + rng.normal(0.0, 0.1, (k, 2)), ankles,
                              np.zeros((k, 2)), np.zeros(k, dtype=bool), np.zeros(k, dtype=int))
        sets.append((targets, tuple(rng.normal(0.0, 0.08, 2))))
    return sets


def test_the_compiled_ik_is_the_numpy_path_bit_for_bit():
    pytest.importorskip("numba")
    if ik_path(KIN) == "numpy":
        pytest.skip("this machine rounds small products otherwise: the numpy path runs")
    rng, base = np.random.default_rng(21), standing_pose(KIN)
    flags = set()
    for n in range(1500):
        sets = _sets(rng, ([1, 1], [5], [3, 1, 2])[n % 3], (0.01, 0.1)[n % 2])
        for (q, exact), (q_np, exact_np) in zip(joint_targets_of(KIN, sets, base),
                                                numpy_joint_targets_of(KIN, sets, base),
                                                strict=True):
            assert q.tobytes() == q_np.tobytes() and exact == exact_np
            flags.add(exact)
    assert flags == {True, False}  # reached, and clipped or out of reach


def test_the_numpy_path_runs_when_the_environment_says_so(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    monkeypatch.setattr(ik.IK_STAGE, "_chosen", {})
    assert ik_path(KIN) == "numpy"


def test_a_copy_of_the_robot_is_not_checked_again(monkeypatch):
    """A trial resumed from a kept past has a deep copy of its kinematics."""
    pytest.importorskip("numba")
    import copy
    checks = []
    monkeypatch.setattr(ik.IK_STAGE, "_same", lambda kin, compiled: checks.append(1) or True)
    monkeypatch.setattr(ik.IK_STAGE, "_chosen", {})
    monkeypatch.setattr(ik.IK_STAGE, "_checked", {})
    copied = copy.deepcopy(KIN, {id(KIN.description): KIN.description})
    assert copied is not KIN and ik_path(KIN) == ik_path(copied) == "compiled"
    assert len(checks) == 1


def test_a_kernel_that_rounds_otherwise_is_not_used(monkeypatch):
    """The check before first use compares bits: a kernel off in the last bit of
    one angle is refused, and the numpy path runs."""
    pytest.importorskip("numba")
    from walking.robot import ik_kernel
    kernel = ik_kernel.joint_targets_kernel

    def off_by_a_bit(*args):
        q, exact = kernel(*args)
        q = q.copy()
        q[0, KIN.legs[0].indices[3]] = np.nextafter(q[0, KIN.legs[0].indices[3]], np.inf)
        return q, exact

    monkeypatch.setattr(ik_kernel, "joint_targets_kernel", off_by_a_bit)
    monkeypatch.setattr(ik.IK_STAGE, "_chosen", {})
    monkeypatch.setattr(ik.IK_STAGE, "_checked", {})
    monkeypatch.delenv("TMH_COMPILED", raising=False)
    assert ik_path(KIN) == "numpy"
