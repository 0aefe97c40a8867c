"""The statistics a claim is confirmed with: t tail, sign-flip test, Holm, BH, power."""

from __future__ import annotations

import itertools
import math

import pytest
from smca_experiments.multiplicity import benjamini_hochberg, holm
from smca_experiments.power import minimal_detectable_effect, required_n, t_power
from smca_experiments.signflip import sign_flip_test
from smca_experiments.stats import SMALLEST_P, paired_t, t_sf, t_two_sided_p

# Two-sided Student-t tail probabilities P(|T| >= t): R's 2 * pt(-t, df), to 10 digits.
KNOWN_T = [
    (2.0, 10, 0.07338803477),
    (2.228138852, 10, 0.05),  # the 97.5% table quantile
    (5.0, 29, 2.536631574e-05),
    (40.0, 29, 6.346877330e-27),
    (1e5, 5, 1.898033447e-24),
    (0.1, 3, 0.9266523488),
    (1.0, 1, 0.5),  # Cauchy: P(|T| >= 1) = 1/2
]


@pytest.mark.parametrize(("t", "df", "expected"), KNOWN_T)
def test_t_tail_matches_known_values(t, df, expected):
    assert t_two_sided_p(t, df) == pytest.approx(expected, rel=1e-8)
    assert t_sf(t, df) == pytest.approx(expected / 2, rel=1e-8)
    assert t_sf(-t, df) == pytest.approx(1 - expected / 2, rel=1e-8)


def test_a_tiny_tail_is_never_zero_nor_the_double_epsilon():
    p = t_two_sided_p(1e9, 30)
    assert 0 < p < 1e-200
    assert t_two_sided_p(math.inf, 3) == SMALLEST_P
    assert paired_t([10.0, 10.1, 9.9, 10.0, 10.05], [0.0] * 5).p < 1e-8


def test_a_deterministic_difference_is_no_t_test():
    same = paired_t([5.0] * 6, [2.0] * 6)
    assert same.method == "deterministic" and same.sd == 0.0
    assert (same.diff, same.low, same.high) == (3.0, 3.0, 3.0)
    assert math.isnan(same.p)  # nothing to test: its sign decides
    assert paired_t([1.0, 2.0], [1.0, 2.0]).p == 1.0


# -- Holm and Benjamini-Hochberg, by hand ---------------------------------------------


def test_holm_by_hand_with_ties_and_p_one():
    # sorted: 0.01, 0.01, 0.04, 1 -> 4 x 0.01, max(0.04, 3 x 0.01), 2 x 0.04, 1 x 1
    assert holm([0.04, 0.01, 1.0, 0.01]) == pytest.approx([0.08, 0.04, 1.0, 0.04])
    # a product above 1 is capped, and later ones stay at least as large
    assert holm([0.3, 0.5, 0.2]) == pytest.approx([0.6, 0.6, 0.6])
    assert holm([1.0, 1.0]) == [1.0, 1.0]


def test_bh_by_hand_with_ties_and_p_one():
    # m = 4, sorted 0.01, 0.01, 0.04, 1: 4/1 x .01 = .04, 4/2 x .01 = .02, 4/3 x .04, 1
    # then the running minimum from the largest down: .02, .02, .0533, 1
    assert benjamini_hochberg([0.04, 0.01, 1.0, 0.01]) == pytest.approx(
        [0.04 * 4 / 3, 0.02, 1.0, 0.02]
    )
    assert benjamini_hochberg([0.01, 0.02, 0.03]) == pytest.approx([0.03, 0.03, 0.03])


def test_a_missing_p_is_left_out_of_the_family():
    got = holm([0.01, math.nan, 0.02])
    assert math.isnan(got[1]) and got[0] == pytest.approx(0.02) and got[2] == pytest.approx(0.02)
    with pytest.raises(ValueError):
        holm([1.5])


# -- the sign-flip test ----------------------------------------------------------------


def enumerated_p(differences, shift=0.0):
    x = [d - shift for d in differences]
    observed = abs(sum(x))
    sums = [
        abs(sum(s * v for s, v in zip(signs, x, strict=True)))
        for signs in itertools.product((-1, 1), repeat=len(x))
    ]
    return sum(total >= observed - 1e-9 for total in sums) / len(sums)


@pytest.mark.parametrize(
    "differences",
    [
        [1.0, 2.0, -0.5, 3.0, 0.7, 1.1],
        [0.2, -0.1, 0.3, 0.0, 0.4, 0.25, -0.05],
        [1.0, 1.0, 2.0, -1.0, 1.0],
    ],
)
def test_sign_flip_p_equals_enumeration(differences):
    got = sign_flip_test(differences, [0.0] * len(differences))
    assert got.method == "sign-flip exact"
    assert got.p == pytest.approx(enumerated_p(differences))
    assert got.p >= 2 / 2 ** len(differences)


def test_sign_flip_interval_inverts_the_test():
    d = [1.0, 2.0, -0.5, 3.0, 0.7, 1.1, 1.9, 0.4, 2.2, 1.3]
    got = sign_flip_test(d, [0.0] * len(d))
    assert min(d) <= got.low < got.diff < got.high <= max(d)
    # just inside the bound the test does not reject at 5%; just outside it does
    width = got.high - got.low
    assert enumerated_p(d, got.low + 1e-6 * width) > 0.05
    assert enumerated_p(d, got.low - 1e-3 * width) <= 0.05
    assert enumerated_p(d, got.high - 1e-6 * width) > 0.05
    assert enumerated_p(d, got.high + 1e-3 * width) <= 0.05


def test_sign_flip_with_few_seeds_cannot_bound_the_interval():
    got = sign_flip_test([1.0, 2.0, 3.0, 4.0, 5.0], [0.0] * 5)
    assert got.p == pytest.approx(2 / 32) and math.isinf(got.low) and math.isinf(got.high)


def test_monte_carlo_beyond_twenty_is_seeded_and_agrees_with_t():
    d = [0.3 * math.sin(i) + 0.2 for i in range(30)]
    first = sign_flip_test(d, [0.0] * 30)
    assert first.method == "sign-flip Monte Carlo"
    assert first == sign_flip_test(d, [0.0] * 30)
    t = paired_t(d, [0.0] * 30)
    assert first.p == pytest.approx(t.p, abs=0.01)
    assert first.low == pytest.approx(t.low, abs=0.02) and first.high == pytest.approx(
        t.high, abs=0.02
    )
    assert first.p > 0


# -- power ---------------------------------------------------------------------------

# Noncentral-t power of the two-sided paired test, both tails (reference values).
KNOWN_POWER = [
    (10, 1.0, 2.0, 0.05, 0.2931756065),
    (30, 0.5, 1.0, 0.01, 0.5025554971),
    (7, 218.0, 156.0, 0.05, 0.8661495255),
]


@pytest.mark.parametrize(("n", "effect", "sd", "alpha", "expected"), KNOWN_POWER)
def test_power_matches_the_noncentral_t(n, effect, sd, alpha, expected):
    assert t_power(n, effect, sd, alpha) == pytest.approx(expected, abs=1e-8)


def test_required_n_and_detectable_effect_agree():
    n = required_n(0.5, 1.0, alpha=0.05)
    assert n == 34  # the textbook figure for d = 0.5 at 80% power, two-sided 5%
    assert t_power(n, 0.5, 1.0) >= 0.8 > t_power(n - 1, 0.5, 1.0)
    assert minimal_detectable_effect(n, 1.0) <= 0.5 < minimal_detectable_effect(n - 1, 1.0)


# -- equivalence (two one-sided tests) -----------------------------------------------


@pytest.mark.parametrize(
    ("n", "effect", "sd", "alpha", "expected"),
    [(10, 1.0, 2.0, 0.05, 0.4272898267711785), (20, 0.3, 1.0, 0.01, 0.14047996902554305)],
)
def test_one_sided_power_matches_the_noncentral_t(n, effect, sd, alpha, expected):
    from smca_experiments.power import one_sided_t_power

    assert one_sided_t_power(n, effect, sd, alpha) == pytest.approx(expected, abs=1e-8)


def test_the_equivalence_p_is_the_larger_one_sided_t_test():
    from smca_experiments.paired import equivalence_p
    from smca_experiments.stats import t_cdf

    d = [0.4, -0.2, 0.1, 0.3, -0.1, 0.2]
    n, margin = len(d), 0.5
    mean = sum(d) / n
    se = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1) / n)
    above = t_sf((mean + margin) / se, n - 1)  # H0: mean <= -margin
    below = t_cdf((mean - margin) / se, n - 1)  # H0: mean >= +margin
    assert equivalence_p(d, [0.0] * n, margin) == pytest.approx(max(above, below))
    assert equivalence_p(d, [0.0] * n, 0.01) > 0.5  # a margin inside the noise: not shown
    with pytest.raises(ValueError, match="positive"):
        equivalence_p(d, [0.0] * n, 0.0)


def test_the_sign_flip_equivalence_p_equals_enumeration():
    from smca_experiments.paired import equivalence_p

    d = [0.4, -0.2, 0.1, 0.3, -0.1, 0.2, 0.05]
    margin = 0.3

    def one_sided(shifted, side):
        observed = side * sum(shifted)
        sums = [
            side * sum(s * x for s, x in zip(signs, shifted, strict=True))
            for signs in itertools.product((-1.0, 1.0), repeat=len(shifted))
        ]
        return sum(v >= observed - 1e-12 for v in sums) / len(sums)

    expected = max(
        one_sided([x + margin for x in d], 1.0), one_sided([x - margin for x in d], -1.0)
    )
    assert equivalence_p(d, [0.0] * len(d), margin, "sign-flip") == pytest.approx(expected)


def test_the_equivalence_power_bound_holds_by_simulation():
    import numpy as np
    from smca_experiments.paired import equivalence_p
    from smca_experiments.power import (
        equivalence_power,
        required_equivalence_n,
        smallest_equivalence_margin,
    )

    n = required_equivalence_n(0.1, 1.0, 0.8, alpha=0.05, power=0.8)
    assert equivalence_power(n, 0.1, 1.0, 0.8) >= 0.8 > equivalence_power(n - 1, 0.1, 1.0, 0.8)
    margin = smallest_equivalence_margin(n, 1.0)
    assert equivalence_power(n, 0.0, 1.0, margin) == pytest.approx(0.8, abs=1e-6)
    rng = np.random.default_rng(5)
    found = [
        equivalence_p(list(rng.normal(0.1, 1.0, n)), [0.0] * n, 0.8) < 0.05 for _ in range(400)
    ]
    assert np.mean(found) >= 0.8 - 0.06  # the bound is a lower bound on the true power
    with pytest.raises(ValueError, match="margin"):
        required_equivalence_n(0.9, 1.0, 0.8)
