"""Compiled stages of the control cycle, each used only where it is its numpy path bit for bit.

A stage (the IK, :mod:`walking.robot.ik`; the measurement,
:mod:`walking.robot.frames`) has a numpy path, the reference, and numba kernels
that do the same operations in the same order (:mod:`walking.robot.kernel_ops`).
:class:`CompiledStage` decides, once per robot and process, whether the kernels
run: not where the environment switches the stage off (``TMH_COMPILED``, see
:data:`STAGES`), not where numba is missing (it is the optional ``compiled``
extra), and only after comparing them with the numpy path to the last bit on
random inputs, since another CPU or BLAS kernel may round small products in
another order. :meth:`CompiledStage.path` says
which path a stage takes.
"""

import logging
import os
from collections.abc import Callable

import numpy as np

_LOG = logging.getLogger(__name__)

#: Every compiled stage, by name. ``TMH_COMPILED`` switches them: ``0`` none (every
#: stage runs its numpy path), unset or ``1`` all, or a comma-separated list of
#: these names, the only ones that may run compiled (``TMH_COMPILED=IK`` keeps the
#: rest on numpy: how ``benchmarks/compiled_stages.py`` measures what each buys).
STAGES = ("IK", "measurement", "IMU attitude", "F/T ZMP", "planned motion", "foot damping",
          "landing quintic", "command")


def switched_on(name: str) -> bool:
    """Whether ``TMH_COMPILED`` lets stage ``name`` run compiled (see :data:`STAGES`);
    a name it lists that is not a stage is an error."""
    value = os.environ.get("TMH_COMPILED", "1").strip()
    if value in ("", "1"):
        return True
    if value == "0":
        return False
    names = {part.strip() for part in value.split(",") if part.strip()}
    unknown = sorted(names - set(STAGES))
    if unknown:
        raise ValueError(f"TMH_COMPILED names no stage {', '.join(map(repr, unknown))}: "
                         f"use 0, 1 or a comma-separated list of {', '.join(STAGES)}")
    return name in names


def same_bits(expected: tuple, got: tuple) -> bool:
    """Whether two tuples of arrays have the same shapes and bytes, array by array
    (a stage's check of its kernels' results against its numpy path's)."""
    return all(e.shape == g.shape and e.tobytes() == g.tobytes()
               for e, g in zip(expected, got, strict=True))


class CompiledStage:
    """One stage's choice between its kernels and its numpy path, per robot.

    Args:
        name: The stage, for messages ("IK", "measurement").
        load: ``load(*robot)`` gives ``(kernels, *tables)``: the kernels (importing
            them compiles them; ImportError where numba is missing) and the
            robot's arrays they take.
        same: ``same(*robot, compiled)``: whether the kernels give the numpy path's
            results to the last bit on random inputs of that robot.
    """

    def __init__(self, name: str, load: Callable[..., tuple], same: Callable[..., bool]):
        if name not in STAGES:
            raise ValueError(f"{name!r} is not in walking.robot.compiled.STAGES")
        self.name, self._load, self._same = name, load, same
        self._chosen: dict[tuple, tuple] = {}
        #: Per robot (its tables' bytes): whether the kernels passed the check.
        self._checked: dict[bytes, bool] = {}

    def __call__(self, *robot) -> tuple | None:
        """``(kernels, *tables)`` for ``robot`` (the objects the tables come from), or
        None for the numpy path; decided once per set of objects (this runs every
        cycle)."""
        key = tuple(map(id, robot))
        found = self._chosen.get(key)
        if found is not None and all(a is b for a, b in zip(found[0], robot, strict=True)):
            return found[1]
        use = self._decide(robot)
        if len(self._chosen) > 64:
            self._chosen.clear()
        self._chosen[key] = (robot, use)  # the objects: their ids stay their own
        return use

    def path(self, *robot) -> str:
        """``"compiled"`` or ``"numpy"``: which path the stage takes for ``robot`` here."""
        return "numpy" if self(*robot) is None else "compiled"

    def _decide(self, robot: tuple) -> tuple | None:
        """The kernels where they may run: not switched off, numba importable, and
        bit for bit the numpy path (checked once per robot and process: a copy of
        the robot has the same tables)."""
        if not switched_on(self.name):
            return None
        try:
            compiled = self._load(*robot)
        except ImportError as error:  # numba missing or broken
            _LOG.info("compiled %s unavailable (%s): the numpy path runs", self.name, error)
            return None
        key = b"".join(np.ascontiguousarray(a).tobytes() for a in compiled[1:])
        if key not in self._checked:
            self._checked[key] = bool(self._same(*robot, compiled))
            if not self._checked[key]:
                _LOG.warning("the compiled %s rounds differently from numpy on this machine: "
                             "the numpy path runs", self.name)
        return compiled if self._checked[key] else None

