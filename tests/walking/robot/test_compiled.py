"""A compiled stage runs only where its kernels passed the bit-for-bit check, which
runs once per robot (its tables), not per object."""

import numpy as np
import pytest

from walking.robot.compiled import STAGES, CompiledStage, switched_on


class _Robot:
    def __init__(self, table):
        self.table = np.asarray(table, dtype=float)


def _stage(checks, passes=True, load_error=False):
    def load(robot):
        if load_error:
            raise ImportError("no numba here")
        return ("kernel", robot.table)

    def same(robot, compiled):
        checks.append(robot)
        return passes

    return CompiledStage("IK", load, same)  # a stage's name, fake kernels


def test_the_check_runs_once_per_robot_and_its_answer_is_kept():
    checks = []
    stage = _stage(checks)
    a, copy, other = _Robot([1.0, 2.0]), _Robot([1.0, 2.0]), _Robot([3.0])
    assert stage(a) == ("kernel", a.table) and stage(a) == ("kernel", a.table)
    assert stage.path(copy) == "compiled"  # the same tables: not checked again
    assert stage.path(other) == "compiled"
    assert checks == [a, other]


def test_kernels_that_fail_the_check_or_do_not_load_are_not_used(monkeypatch):
    monkeypatch.delenv("TMH_COMPILED", raising=False)
    checks = []
    assert _stage(checks, passes=False)(_Robot([1.0])) is None
    assert _stage(checks, load_error=True).path(_Robot([1.0])) == "numpy"
    assert len(checks) == 1  # a stage that does not load is not checked


def test_the_environment_switches_every_stage_off(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "0")
    checks = []
    assert _stage(checks).path(_Robot([1.0])) == "numpy" and not checks


def test_the_environment_can_name_the_stages_that_run_compiled(monkeypatch):
    monkeypatch.setenv("TMH_COMPILED", "IK, measurement")
    assert [switched_on(name) for name in STAGES] == [True, True] + [False] * (len(STAGES) - 2)
    monkeypatch.setenv("TMH_COMPILED", "1")
    assert all(map(switched_on, STAGES))
    monkeypatch.setenv("TMH_COMPILED", "ik")  # names are the stages' own
    with pytest.raises(ValueError, match="no stage 'ik'"):
        switched_on("IK")
    with pytest.raises(ValueError, match="not in"):
        CompiledStage("no such stage", lambda: (), lambda compiled: True)
