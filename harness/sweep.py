"""Searches over trials: bisection for the largest value a trial survives."""

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class BisectionResult:
    """Outcome of a bisection on a magnitude.

    Attributes:
        limit: Largest magnitude that succeeded (within ``resolution``).
        resolution: Width of the final bracket.
        capped: Whether even the upper end of the range succeeded (the true limit
            is at least ``limit``).
        probes: Every (magnitude, succeeded) pair tried, in order.
    """

    limit: float
    resolution: float
    capped: bool
    probes: tuple[tuple[float, bool], ...]


def bisect_limit(
    succeeds: Callable[[float], bool], low: float, high: float, resolution: float
) -> BisectionResult:
    """Largest magnitude in [low, high] for which ``succeeds`` holds, assuming monotony.

    ``low`` must succeed; if ``high`` succeeds too, the result is capped at ``high``.

    Raises:
        ValueError: If ``low`` already fails, or the range or resolution is empty.
    """
    if not (high > low and resolution > 0):
        raise ValueError(f"need high > low and resolution > 0, got [{low}, {high}], {resolution}")
    probes: list[tuple[float, bool]] = []

    def probe(value: float) -> bool:
        ok = bool(succeeds(value))
        probes.append((value, ok))
        return ok

    if not probe(low):
        raise ValueError(f"the search's lower end {low} already fails")
    if probe(high):
        return BisectionResult(high, 0.0, True, tuple(probes))
    while high - low > resolution:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if probe(middle) else (low, middle)
    return BisectionResult(low, high - low, False, tuple(probes))
