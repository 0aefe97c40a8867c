"""Paired differences over seeds, checked against hand computations."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from smca_experiments.paired import BOOTSTRAP_SEED, paired_difference, proportion_interval
from smca_experiments.stats import bootstrap_mean_interval

UPPER = [3.0, 5.0, 4.0, 8.0]
LOWER = [1.0, 2.0, 4.0, 3.0]  # differences 2, 3, 0, 5


def t3_cdf(t: float) -> float:
    """Student-t CDF for 3 degrees of freedom in closed form."""
    theta = math.atan(t / math.sqrt(3.0))
    return 0.5 + (theta + math.sin(theta) * math.cos(theta)) / math.pi


def test_paired_t_matches_the_hand_computation():
    d = paired_difference(UPPER, LOWER, "t")
    # mean 2.5; sample variance (0.25 + 0.25 + 6.25 + 6.25) / 3 = 13/3
    se = math.sqrt(13.0 / 3.0 / 4.0)
    t = 2.5 / se
    assert d.diff == pytest.approx(2.5) and d.n == 4 and d.interval == "t"
    assert d.p == pytest.approx(2.0 * (1.0 - t3_cdf(t)), abs=1e-9)
    assert d.p == pytest.approx(0.0957, abs=5e-4)
    half = 3.182446305284263 * se  # t quantile 0.975 with 3 degrees of freedom
    assert (d.low, d.high) == (pytest.approx(2.5 - half), pytest.approx(2.5 + half))


def test_the_pairing_is_by_position_and_the_sign_is_upper_minus_lower():
    d = paired_difference(LOWER, UPPER, "t")
    assert d.diff == pytest.approx(-2.5) and d.high < 2.5
    shuffled = paired_difference(UPPER, LOWER[::-1], "t")
    assert shuffled.diff == pytest.approx(2.5) and shuffled.p != pytest.approx(
        paired_difference(UPPER, LOWER, "t").p
    )


def test_equal_differences_have_no_spread():
    same = paired_difference([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], "t")
    assert (same.diff, same.low, same.high, same.p) == (0.0, 0.0, 0.0, 1.0)
    shifted = paired_difference([2.0, 3.0, 4.0], [1.0, 2.0, 3.0], "sign-flip")
    assert (shifted.diff, shifted.low, shifted.high) == (1.0, 1.0, 1.0)
    assert shifted.method == "deterministic" and math.isnan(shifted.p)


def test_bootstrap_interval_is_close_to_the_exact_bootstrap():
    data = np.array([0.1, 0.4, 0.45, 0.9])
    means = sorted(np.mean(pick) for pick in itertools.product(data, repeat=4))
    low, high = np.quantile(means, [0.025, 0.975])
    got = bootstrap_mean_interval(data, seed=BOOTSTRAP_SEED)
    assert got.low == pytest.approx(low, abs=0.02) and got.high == pytest.approx(high, abs=0.02)
    assert bootstrap_mean_interval(data, seed=BOOTSTRAP_SEED) == got  # seeded: repeatable


def test_proportions_keep_their_interval_inside_zero_and_one():
    values = [0.0, 0.0, 0.0, 0.02, 0.0, 1.0, 1.0]
    summary = proportion_interval(values)
    assert 0.0 <= summary["low"] <= summary["mean"] <= summary["high"] <= 1.0
    d = paired_difference(
        [1.0, 1.0, 0.9, 1.0, 0.8, 1.0, 1.0], [0.0, 0.1, 0.0, 0.0, 0.2, 0.0, 0.3], "sign-flip"
    )
    assert -1.0 <= d.low <= d.diff <= d.high <= 1.0 and d.method == "sign-flip exact"
    with pytest.raises(ValueError, match="proportion"):
        proportion_interval([0.5, 1.5])


def test_unpaired_or_single_seed_input_is_refused():
    with pytest.raises(ValueError, match="equal lengths"):
        paired_difference([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="at least 2"):
        paired_difference([1.0], [2.0])
    with pytest.raises(ValueError, match="method"):
        paired_difference(UPPER, LOWER, "bootstrap")
