"""Student-t quantiles and intervals against published table values."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from experiments.stats import mean_ci, t_cdf, t_quantile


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
