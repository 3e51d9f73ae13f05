"""Searches over trials: bisection for the largest magnitude a trial survives.

A search is a generator: it yields the value to try next, receives whether the
trial at that value succeeded, and returns a :class:`BisectionResult`. The runner
drives many such generators at once on an executor, so independent searches (one
per model, per direction, per sweep point) run in parallel while each bisection
stays sequential.
"""

from collections.abc import Callable, Generator
from dataclasses import dataclass


@dataclass(frozen=True)
class BisectionResult:
    """Outcome of a bisection from ``low`` towards ``high``.

    Attributes:
        limit: Farthest value from ``low`` that succeeded (None if ``low`` failed).
        resolution: Width of the final bracket (0 when capped).
        capped: Whether even ``high`` succeeded (the true limit is beyond it).
        probes: Every (value, succeeded) pair tried, in order.
    """

    limit: float | None
    resolution: float
    capped: bool
    probes: tuple[tuple[float, bool], ...]


def bisection(low: float, high: float, resolution: float) -> Generator[float, bool, BisectionResult]:
    """Bisect between ``low`` (expected to succeed) and ``high``, assuming monotony.

    Raises:
        ValueError: If the range is empty or the resolution is not positive.
    """
    if low == high or not resolution > 0:
        raise ValueError(f"need low != high and resolution > 0, got [{low}, {high}], {resolution}")
    probes: list[tuple[float, bool]] = []

    def record(value: float, ok: bool) -> bool:
        probes.append((value, bool(ok)))
        return bool(ok)

    if not record(low, (yield low)):
        return BisectionResult(None, abs(high - low), False, tuple(probes))
    if record(high, (yield high)):
        return BisectionResult(high, 0.0, True, tuple(probes))
    good, bad = low, high
    while abs(bad - good) > resolution:
        middle = 0.5 * (good + bad)
        if record(middle, (yield middle)):
            good = middle
        else:
            bad = middle
    return BisectionResult(good, abs(bad - good), False, tuple(probes))


def bisect_limit(
    succeeds: Callable[[float], bool], low: float, high: float, resolution: float
) -> BisectionResult:
    """Run :func:`bisection` synchronously with a predicate.

    Raises:
        ValueError: If ``low`` already fails, or the range or resolution is empty.
    """
    search = bisection(low, high, resolution)
    value = next(search)
    try:
        while True:
            value = search.send(succeeds(value))
    except StopIteration as stop:
        result: BisectionResult = stop.value
    if result.limit is None:
        raise ValueError(f"the search's lower end {low} already fails")
    return result
