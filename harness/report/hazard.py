"""Falls per metre: the terrain's outcome as a hazard rate, and two rates compared.

A terrain trial either crosses the square or falls somewhere in it. If a fall is
equally likely on every metre of tiles (a constant hazard ``lam`` [1/m], the
memoryless model), the trials' falls and metres walked estimate it by

    lam = falls / metres,

the crossing rate it predicts for a square of length ``L`` is ``exp(-lam L)``,
and two controllers' hazards compare by an exact test that uses every trial's
distance, not only whether it crossed (more power than a success count: a fall
at 0.3 m and one at 3.9 m differ). The fit of the model shows in the predicted
against the observed crossing rate.

- :func:`fall_rate`: the hazard with its exact (Garwood) 95 % interval;
  :func:`square_fall_rate` that of terrain trials, from their metrics;
- :func:`rate_ratio_test`: B's hazard against A's, the exact conditional test
  (given the falls of both, B's count is binomial with B's share of the metres
  under "equal hazards"), two-sided; :func:`stratified_rate_ratio_test` the same
  over strata (tile sizes) whose hazards differ, so that pooling them cannot
  mislead (a controller that falls at once on small tiles walks few of its
  metres there).

Pure Python: Poisson and binomial tails are summed exactly; interval ends are
found by bisection on them.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from harness.report.paired import binomial_pmf, two_sided_p


def _poisson_cdf(k: int, mean: float) -> float:
    """P(X <= k) for X ~ Poisson(mean)."""
    if k < 0:
        return 0.0
    term = total = math.exp(-mean)
    for i in range(1, k + 1):
        term *= mean / i
        total += term
    return min(1.0, total)


def _bisect(f, low: float, high: float, iterations: int = 200) -> float:
    """The root of an increasing ``f`` on [low, high] (f(low) < 0 < f(high))."""
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        if f(mid) < 0:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def poisson_interval(k: int, alpha: float = 0.05) -> tuple[float, float]:
    """The exact (Garwood) two-sided interval of a Poisson mean from ``k`` events."""
    if k < 0:
        raise ValueError(f"need k >= 0 events, got {k}")
    high_end = k + 10.0 * math.sqrt(k + 1.0) + 10.0  # far beyond the upper end
    # upper: P(X <= k | mean) = alpha / 2; lower: P(X >= k | mean) = alpha / 2
    upper = _bisect(lambda m: alpha / 2 - _poisson_cdf(k, m), 0.0, high_end)
    lower = 0.0 if k == 0 else _bisect(
        lambda m: (1.0 - _poisson_cdf(k - 1, m)) - alpha / 2, 0.0, high_end)
    return lower, upper


@dataclass(frozen=True)
class FallRate:
    """Falls per metre on the tiles.

    Attributes:
        falls: Falls inside the square.
        metres: Metres walked into the square, summed over the trials [m].
        rate: ``falls / metres`` [1/m] (nan without metres).
        low: Lower end of its exact 95 % interval [1/m].
        high: Upper end [1/m].
    """

    falls: int
    metres: float
    rate: float
    low: float
    high: float

    def crossing(self, length_m: float) -> float:
        """The crossing rate the hazard predicts for a square ``length_m`` long."""
        return math.exp(-self.rate * length_m)


def fall_rate(falls: int, metres: float) -> FallRate:
    """The hazard of ``falls`` over ``metres`` walked, with its 95 % interval."""
    if falls < 0 or metres < 0:
        raise ValueError(f"need falls >= 0 and metres >= 0, got {falls} and {metres}")
    if metres == 0:
        return FallRate(falls, 0.0, math.nan, math.nan, math.nan)
    low, high = poisson_interval(falls)
    return FallRate(falls, float(metres), falls / metres, low / metres, high / metres)


def square_fall_rate(trials: Sequence[dict], size_m: float) -> FallRate:
    """The hazard of terrain trials (their metrics: ``fell``,
    ``distance_before_fall_m``) in a square ``size_m`` long: the falls inside it
    over the metres walked into it. A fall past the far edge (stepping off the last
    tiles) is no fall in the square."""
    falls = sum(bool(t.get("fell")) and t["distance_before_fall_m"] < size_m - 1e-9
                for t in trials)
    return fall_rate(falls, sum(t["distance_before_fall_m"] for t in trials))


def rate_ratio_test(a: FallRate, b: FallRate) -> float:
    """Two-sided exact p-value of "B falls per metre as often as A": given the
    falls of both, B's are binomial with B's share of the metres. nan when either
    walked no metres."""
    return stratified_rate_ratio_test([(a, b)])


def stratified_rate_ratio_test(strata: Sequence[tuple[FallRate, FallRate]]) -> float:
    """:func:`rate_ratio_test` over strata (tile sizes) whose hazards may differ:
    "in every stratum B's hazard equals A's". Given each stratum's falls, B's total
    is a sum of independent binomials (each with B's share of that stratum's
    metres); the p-value sums the probability of every total no more likely than
    the observed one. Strata where either walked no metres are left out; nan when
    none is left."""
    pmf, observed, used = [1.0], 0, 0
    for a, b in strata:
        if a.metres == 0 or b.metres == 0:
            continue
        used += 1
        n = a.falls + b.falls
        stratum = binomial_pmf(n, b.metres / (a.metres + b.metres))
        pmf = [sum(pmf[j] * stratum[i - j] for j in range(max(0, i - n), min(i, len(pmf) - 1) + 1))
               for i in range(len(pmf) + n)]
        observed += b.falls
    return two_sided_p(pmf, observed) if used else math.nan
