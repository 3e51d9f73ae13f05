"""Exception tree of the walking framework, and the argument check that raises it.

Failures of third-party code (qpsolvers backends, scipy) are caught and re-raised
as one of these, so callers never depend on a backend's own exception types.
"""


import math


class WalkingError(Exception):
    """Base class of every error raised by :mod:`walking`."""


class ModelDefinitionError(WalkingError, ValueError):
    """A dynamics model was given parameters it cannot use (e.g. a negative mass)."""


class PlanningError(WalkingError):
    """The dynamic planner could not produce a plan."""


class NoPathFound(PlanningError):
    """A* found no path: the goal is unreachable, or start or goal lie in an obstacle."""


class StateError(WalkingError, ValueError):
    """A state or measurement vector has the wrong shape or non-finite entries."""


class SolverError(WalkingError):
    """The QP solver failed or is not installed."""


def check_positive(**values: float) -> None:
    """Raise ModelDefinitionError naming the first value that is not positive and finite."""
    for name, value in values.items():
        if not (math.isfinite(value) and value > 0):
            raise ModelDefinitionError(f"{name} must be positive and finite, got {value}")
