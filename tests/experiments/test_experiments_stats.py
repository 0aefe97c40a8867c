"""Student-t quantiles and intervals against published table values."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from smca_experiments.stats import mean_ci, t_cdf, t_quantile


@pytest.mark.parametrize(
    ("p", "df", "expected"),
    [
        (0.975, 1, 12.706),
        (0.975, 2, 4.303),
        (0.975, 4, 2.776),
        (0.975, 9, 2.262),
        (0.975, 29, 2.045),
        (0.975, 120, 1.980),
        (0.95, 10, 1.812),
        (0.995, 5, 4.032),
        (0.9995, 1, 636.619),
        (0.975, 10**6, 1.960),
    ],
)
def test_t_quantile_matches_the_table(p: float, df: float, expected: float) -> None:
    assert t_quantile(p, df) == pytest.approx(expected, abs=5e-4)


def test_t_quantile_is_odd_and_falls_to_the_normal_one() -> None:
    assert t_quantile(0.025, 4) == -t_quantile(0.975, 4)
    assert t_quantile(0.5, 3) == 0.0
    values = [t_quantile(0.975, df) for df in (1, 2, 3, 5, 10, 100, 10**4, 10**5, 10**6)]
    assert values == sorted(values, reverse=True)
    assert values[-1] == pytest.approx(1.959964, abs=1e-5)


@given(
    st.floats(min_value=0.501, max_value=0.9999),
    st.floats(min_value=0.5, max_value=500.0),
)
def test_t_quantile_inverts_the_cdf(p: float, df: float) -> None:
    assert t_cdf(t_quantile(p, df), df) == pytest.approx(p, abs=1e-10)


@pytest.mark.parametrize(("p", "df"), [(0.0, 3), (1.0, 3), (0.9, 0), (0.9, -1)])
def test_t_quantile_rejects_bad_arguments(p: float, df: float) -> None:
    with pytest.raises(ValueError):
        t_quantile(p, df)


def test_mean_ci_of_five_values() -> None:
    interval = mean_ci([1, 2, 3, 4, 5])
    half = 2.776445 * math.sqrt(2.5 / 5)
    assert interval.mean == 3.0 and interval.n == 5
    assert interval.half_width == pytest.approx(half, rel=1e-6)
    assert (interval.low, interval.high) == pytest.approx((3 - half, 3 + half), rel=1e-6)


def test_mean_ci_with_one_value_has_no_interval() -> None:
    interval = mean_ci([2.5])
    assert interval.mean == 2.5 and math.isnan(interval.low) and math.isnan(interval.half_width)
    with pytest.raises(ValueError):
        mean_ci([])


def test_mean_ci_covers_the_true_mean_95_percent_of_the_time_with_five_seeds() -> None:
    rng = np.random.default_rng(0)
    samples = rng.normal(10.0, 3.0, size=(4000, 5))
    covered = sum(interval.low <= 10.0 <= interval.high for interval in map(mean_ci, samples))
    assert covered / 4000 == pytest.approx(0.95, abs=0.012)


def test_paired_t_against_a_hand_computation():
    # differences 1, 1, 2, 2: mean 1.5, sd sqrt(1/3), se sqrt(1/12), t = 1.5 / se = 5.196
    from smca_experiments.stats import paired_t

    got = paired_t([1, 2, 3, 4], [0, 1, 1, 2])
    se = (1 / 12) ** 0.5
    assert got.diff == pytest.approx(1.5) and got.n == 4
    assert got.high - got.diff == pytest.approx(3.182446305284263 * se)  # t(0.975, 3)
    assert got.p == pytest.approx(0.013846832988859026, rel=1e-9)  # 2 (1 - T3(5.196))
    # the same difference on every seed: no t-test (p NaN, its sign decides)
    assert math.isnan(paired_t([2, 2], [1, 1]).p) and paired_t([1, 2], [1, 2]).p == 1.0
    with pytest.raises(ValueError, match="differ in length"):
        paired_t([1, 2], [1])


def test_bootstrap_interval_of_a_proportion_stays_in_0_1():
    from smca_experiments.stats import bootstrap_mean_interval

    got = bootstrap_mean_interval([0.0, 1.0, 1.0, 1.0, 0.98, 1.0])
    assert 0.0 <= got.low <= got.mean <= got.high <= 1.0
    assert bootstrap_mean_interval([0.2, 0.4, 0.9]) == bootstrap_mean_interval([0.2, 0.4, 0.9])
    assert bootstrap_mean_interval([1.0]).n == 1
