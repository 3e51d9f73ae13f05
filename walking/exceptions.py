"""Exception tree of the walking framework, the argument check that raises it, and
the hint an unknown key's error gives.

Failures of third-party code (qpsolvers backends, scipy) are caught and re-raised
as one of these, so callers never depend on a backend's own exception types.
"""

import difflib
import math
from collections.abc import Iterable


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


def did_you_mean(name: str, options: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the option closest to a mistyped ``name``, or
    ``""`` when none is close."""
    close = difflib.get_close_matches(name, list(options), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def unknown_key_hint(key: str, allowed: Iterable[str]) -> str:
    """What an unknown ``key`` of a table could have been: the closest of the
    ``allowed`` keys, if one is close, then all of them (a sentence to append)."""
    allowed = sorted(allowed)
    return f"{did_you_mean(key, allowed)} Allowed here: {', '.join(allowed)}."
