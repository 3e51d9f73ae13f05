"""Paired statistics of two controllers on identical trials: known values."""

import math

import pytest

from harness.report.paired import paired_outcomes, paired_signs, sign_test_p, wilson_interval


def test_the_wilson_interval_has_its_textbook_values():
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    low, high = wilson_interval(8, 30)
    assert (low, high) == (pytest.approx(0.1418, abs=1e-4), pytest.approx(0.4445, abs=1e-4))
    low, high = wilson_interval(10, 10)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.7225, abs=1e-4)


@pytest.mark.parametrize("k, n", [(-1, 3), (4, 3), (0, 0)])
def test_the_wilson_interval_refuses_impossible_counts(k, n):
    with pytest.raises(ValueError):
        wilson_interval(k, n)


def test_the_sign_test_is_the_exact_binomial_tail():
    assert sign_test_p(0, 5) == pytest.approx(2 / 32)
    assert sign_test_p(5, 5) == pytest.approx(2 / 32)
    assert sign_test_p(2, 6) == pytest.approx(2 * (1 + 6 + 15) / 64)
    assert sign_test_p(3, 6) == 1.0  # the middle: both tails overlap, capped at 1
    assert sign_test_p(0, 0) == 1.0
    for n in range(1, 12):  # symmetric in which way the pairs went
        for k in range(n + 1):
            assert sign_test_p(k, n) == pytest.approx(sign_test_p(n - k, n))


def test_paired_outcomes_count_every_pair_once_and_test_the_discordant_ones():
    a = [True, True, False, False, False, False, False, True]
    b = [True, False, True, True, True, True, False, True]
    out = paired_outcomes(a, b)
    assert (out.pairs, out.both, out.only_a, out.only_b, out.neither) == (8, 2, 1, 4, 1)
    assert out.both + out.only_a + out.only_b + out.neither == out.pairs
    assert out.p_value == pytest.approx(sign_test_p(4, 5))
    assert paired_outcomes(b, a).p_value == pytest.approx(out.p_value)


def test_paired_signs_tie_what_the_tolerance_cannot_tell_apart():
    out = paired_signs([150, 160, 140, 170], [160, 160, 135, 190], tolerance=5)
    assert (out.b_higher, out.b_lower, out.ties) == (2, 0, 2)
    assert out.median_difference == pytest.approx(5.0)  # of 10, 0, -5, 20
    assert out.p_value == pytest.approx(0.5)
    assert math.isnan(paired_signs([], []).median_difference)
    with pytest.raises(ValueError):
        paired_signs([1.0], [1.0, 2.0])
