"""Two controllers on identical trials: how sure a difference is.

Every model of a Table 2 experiment runs the same trials (robot, seeds, tiles,
pushes), so the fair test of "does B walk better than A" pairs them trial by trial
instead of comparing two rates as if they came from different robots:

- :func:`wilson_interval`: a 95 % interval for a success rate (k of n), honest at
  0 and n where the normal approximation is not;
- :func:`paired_outcomes`: successes in pairs (both, only A, only B, neither) and
  the exact McNemar test (a two-sided binomial test on the pairs where only one
  succeeded: under "no difference" each such pair goes either way with p = 1/2);
- :func:`paired_signs`: a paired number (a distance, a withstood force) as B above
  A, below it, tied, the exact sign test on the untied pairs, and the median of
  B - A.

Pure Python and numpy; p-values are exact binomial tails, so there is no
approximation to doubt at the sample sizes of Table 2 (10 to 30 pairs).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: The normal quantile of a two-sided 95 % interval.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a success rate, (low, high) in [0, 1].

    Raises:
        ValueError: If ``trials`` < 1 or ``successes`` is not in [0, trials].
    """
    if trials < 1 or not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials and trials >= 1, got "
                         f"{successes} of {trials}")
    p, n = successes / trials, trials
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def binomial_pmf(n: int, p: float) -> list[float]:
    """P(X = i) for i = 0..n, X ~ Binomial(n, p)."""
    return [math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(n + 1)]


def two_sided_p(pmf: Sequence[float], k: int) -> float:
    """Exact two-sided p-value of outcome ``k`` of a discrete distribution: the
    total probability of every outcome no more likely than ``k`` (as R's
    ``binom.test``)."""
    observed = pmf[k] * (1 + 1e-7)  # ties up to rounding count as as likely
    return min(1.0, sum(q for q in pmf if q <= observed))


def binomial_test_p(k: int, n: int, p: float) -> float:
    """Two-sided exact binomial p-value of ``k`` of ``n`` at success probability
    ``p`` (:func:`two_sided_p`); 1 when ``n`` is 0."""
    if not 0 <= k <= n or not 0.0 < p < 1.0:
        raise ValueError(f"need 0 <= k <= n and 0 < p < 1, got k = {k}, n = {n}, p = {p}")
    if n == 0:
        return 1.0
    return two_sided_p(binomial_pmf(n, p), k)


def sign_test_p(k: int, n: int) -> float:
    """Two-sided exact binomial p-value of ``k`` of ``n`` going one way (p = 1/2).

    1 when ``n`` is 0 (nothing to test).
    """
    return binomial_test_p(k, n, 0.5)


@dataclass(frozen=True)
class PairedOutcomes:
    """Successes of controllers A and B on the same trials.

    Attributes:
        pairs: Trials both ran.
        both: Both succeeded.
        only_a: A succeeded and B did not.
        only_b: B succeeded and A did not.
        neither: Both failed.
        p_value: Exact McNemar test of "A and B succeed equally often" (two-sided).
    """

    pairs: int
    both: int
    only_a: int
    only_b: int
    neither: int
    p_value: float


def paired_outcomes(a: Sequence[bool], b: Sequence[bool]) -> PairedOutcomes:
    """Pair two controllers' successes trial by trial (equal-length sequences)."""
    if len(a) != len(b):
        raise ValueError(f"paired outcomes need equal lengths, got {len(a)} and {len(b)}")
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    only_a, only_b = int(np.sum(a & ~b)), int(np.sum(b & ~a))
    return PairedOutcomes(pairs=int(a.size), both=int(np.sum(a & b)), only_a=only_a,
                          only_b=only_b, neither=int(np.sum(~a & ~b)),
                          p_value=sign_test_p(only_b, only_a + only_b))


@dataclass(frozen=True)
class PairedSigns:
    """A number both controllers produced on the same trials, B against A.

    Attributes:
        pairs: Trials both ran.
        b_higher: Pairs where B's value exceeds A's by more than the tolerance.
        b_lower: Pairs where it is below A's by more than the tolerance.
        ties: The rest.
        p_value: Exact sign test on the untied pairs (two-sided).
        median_difference: Median of B - A over all pairs (nan without pairs).
    """

    pairs: int
    b_higher: int
    b_lower: int
    ties: int
    p_value: float
    median_difference: float


def paired_signs(a: Sequence[float], b: Sequence[float], tolerance: float = 0.0
                 ) -> PairedSigns:
    """Compare B with A pair by pair; differences within ``tolerance`` are ties
    (e.g. a search's resolution: two limits one bracket apart are not told apart)."""
    if len(a) != len(b):
        raise ValueError(f"paired values need equal lengths, got {len(a)} and {len(b)}")
    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    higher, lower = int(np.sum(d > tolerance)), int(np.sum(d < -tolerance))
    return PairedSigns(pairs=int(d.size), b_higher=higher, b_lower=lower,
                       ties=int(d.size) - higher - lower,
                       p_value=sign_test_p(higher, higher + lower),
                       median_difference=float(np.median(d)) if d.size else math.nan)
