"""Mean and Student-t confidence interval over seeds, with no dependency beyond the stdlib.

With a handful of seeds the normal 1.96 understates the interval badly (with 5 seeds the
right factor is 2.776), so the quantile comes from the t distribution itself: its CDF by
the regularised incomplete beta function, inverted by Newton's method. Accurate to about
1e-10 for any degrees of freedom, integer or not.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from statistics import NormalDist

_LARGE_DF = 1e5
"""Beyond this the Cornish-Fisher expansion matches the t quantile to about 1e-11,
while the continued fraction needs ever more terms."""


@dataclass(frozen=True)
class Interval:
    """A sample mean with its two-sided confidence interval; bounds are NaN for n < 2."""

    mean: float
    low: float
    high: float
    half_width: float
    n: int
    confidence: float


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> Interval:
    """Mean of `values` and the Student-t interval for it (sample standard deviation)."""
    data = [float(value) for value in values]
    n = len(data)
    if n == 0:
        raise ValueError("mean_ci needs at least one value")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    mean = math.fsum(data) / n
    if n < 2:
        return Interval(mean, math.nan, math.nan, math.nan, n, confidence)
    variance = math.fsum((value - mean) ** 2 for value in data) / (n - 1)
    half = t_quantile(0.5 + confidence / 2.0, n - 1) * math.sqrt(variance / n)
    return Interval(mean, mean - half, mean + half, half, n, confidence)


def t_quantile(p: float, df: float) -> float:
    """The `p` quantile of Student's t with `df` degrees of freedom (`df` > 0)."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"p must lie in (0, 1), got {p}")
    if not df > 0.0:
        raise ValueError(f"df must be positive, got {df}")
    if p < 0.5:
        return -t_quantile(1.0 - p, df)
    if p == 0.5:
        return 0.0
    if df == 1.0:
        return math.tan(math.pi * (p - 0.5))
    if df == 2.0:
        return (2.0 * p - 1.0) / math.sqrt(2.0 * p * (1.0 - p))
    if df > _LARGE_DF:
        return _cornish_fisher(p, df)
    return _newton(p, df)


def _cornish_fisher(p: float, df: float) -> float:
    """t quantile from the normal one by its expansion in 1/df (Abramowitz-Stegun 26.7.5)."""
    z = NormalDist().inv_cdf(p)
    z2 = z * z
    g1 = (z2 + 1.0) * z / 4.0
    g2 = ((5.0 * z2 + 16.0) * z2 + 3.0) * z / 96.0
    g3 = (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) * z / 384.0
    g4 = ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) * z / 92160.0
    return z + g1 / df + g2 / df**2 + g3 / df**3 + g4 / df**4


def _newton(p: float, df: float) -> float:
    """Solve t_cdf(t) = p for p > 1/2, starting from the normal quantile.

    On t > 0 the CDF is concave and the t quantile exceeds the normal one, so Newton's
    steps from the normal quantile rise monotonically to the root without overshooting.
    """
    t = NormalDist().inv_cdf(p)
    for _ in range(200):
        step = (p - t_cdf(t, df)) / _t_pdf(t, df)
        t += step
        if abs(step) <= 1e-13 * max(1.0, abs(t)):
            break
    return t


def t_cdf(t: float, df: float) -> float:
    """P(T <= t) for Student's t with `df` degrees of freedom."""
    x = df / (df + t * t)
    tail = 0.5 * _incomplete_beta(df / 2.0, 0.5, x)
    return 1.0 - tail if t > 0 else tail


SMALLEST_P = 5e-324
"""A p-value below the smallest positive double is reported as this one, never as 0."""


def t_sf(t: float, df: float) -> float:
    """P(T > t), from the incomplete beta directly (never as 1 - cdf, which loses every
    digit below 1e-16 and prints 2.2e-16 or 0 for a tiny tail)."""
    if t < 0:
        return 1.0 - t_sf(-t, df)
    return 0.5 * t_two_sided_p(t, df)


def t_two_sided_p(t: float, df: float) -> float:
    """P(|T| >= |t|) = I_{df / (df + t^2)}(df / 2, 1 / 2), at least :data:`SMALLEST_P`."""
    if not df > 0.0:
        raise ValueError(f"df must be positive, got {df}")
    if math.isinf(t):
        return SMALLEST_P
    x = df / (df + t * t)
    return min(1.0, max(_incomplete_beta(df / 2.0, 0.5, x), SMALLEST_P))


def _t_pdf(t: float, df: float) -> float:
    log_norm = math.lgamma((df + 1.0) / 2.0) - math.lgamma(df / 2.0) - 0.5 * math.log(df * math.pi)
    return math.exp(log_norm - (df + 1.0) / 2.0 * math.log1p(t * t / df))


def _incomplete_beta(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b), by its continued fraction on the fast side."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = (
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(log_front) * _beta_fraction(a, b, x) / a
    return 1.0 - math.exp(log_front) * _beta_fraction(b, a, 1.0 - x) / b


def _beta_fraction(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta, by the modified Lentz method."""
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    fraction = d
    for m in range(1, 10_000):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            fraction *= c * d
        if abs(c * d - 1.0) < 1e-15:
            break
    return fraction


@dataclass(frozen=True)
class PairedTest:
    """Mean of per-seed differences a - b, its two-sided interval and the two-sided
    p-value (H0: mean difference 0), both from one ``method``: ``"t"`` (the paired
    t-test), ``"sign-flip exact"`` / ``"sign-flip Monte Carlo"`` (the permutation test
    of :mod:`smca_experiments.signflip`) or ``"deterministic"`` (every seed gives the same
    difference: no test, see :func:`paired_t`). ``sd`` is the differences' sample standard
    deviation and ``d_z`` the mean over it (NaN where sd is 0)."""

    diff: float
    low: float
    high: float
    p: float
    n: int
    sd: float = math.nan
    d_z: float = math.nan
    method: str = "t"


def paired_t(a: Iterable[float], b: Iterable[float], confidence: float = 0.95) -> PairedTest:
    """The paired t-test of ``a`` against ``b`` (one value per seed, in seed order).

    With n < 2 the interval and p are NaN. When every difference is the same (the
    standard error is 0, as for a deterministic quantity such as a learner's bytes) there
    is nothing to test: the result says ``method="deterministic"``, the interval is the
    point, and p is 1 for a difference of 0 and NaN otherwise (no test; a reader decides
    it by its sign, and a family's correction leaves it out, as it would a p of 0).
    Otherwise p comes from the t survival function (:func:`t_two_sided_p`): never 0."""
    xs, ys = [float(v) for v in a], [float(v) for v in b]
    if len(xs) != len(ys):
        raise ValueError(f"paired samples differ in length: {len(xs)} and {len(ys)}")
    if not xs:
        raise ValueError("paired_t needs at least one pair")
    d = [x - y for x, y in zip(xs, ys, strict=True)]
    n = len(d)
    mean = math.fsum(d) / n
    if n < 2:
        return PairedTest(mean, math.nan, math.nan, math.nan, n)
    variance = math.fsum((v - mean) ** 2 for v in d) / (n - 1)
    sd = math.sqrt(variance)
    se = sd / math.sqrt(n)
    if se == 0.0 or se <= 1e-15 * max(abs(mean), 1e-300):
        p = 1.0 if mean == 0.0 else math.nan
        return PairedTest(mean, mean, mean, p, n, 0.0, math.nan, "deterministic")
    half = t_quantile(0.5 + confidence / 2.0, n - 1) * se
    p = t_two_sided_p(mean / se, n - 1)
    return PairedTest(mean, mean - half, mean + half, p, n, sd, mean / sd, "t")


def bootstrap_mean_interval(
    values: Iterable[float],
    confidence: float = 0.95,
    resamples: int = 10_000,
    seed: int = 0,
) -> Interval:
    """Mean and percentile-bootstrap interval over the values (seeds resampled with
    replacement). Means of values in [0, 1] stay in [0, 1], so the interval of a
    proportion does too. Deterministic for a ``seed``; bounds are NaN for n < 2."""
    import numpy as np

    data = np.asarray([float(v) for v in values])
    n = len(data)
    if n == 0:
        raise ValueError("bootstrap_mean_interval needs at least one value")
    mean = float(data.mean())
    if n < 2:
        return Interval(mean, math.nan, math.nan, math.nan, n, confidence)
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, n, size=(resamples, n))].mean(axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = (float(q) for q in np.quantile(means, [tail, 1.0 - tail]))
    return Interval(mean, low, high, (high - low) / 2.0, n, confidence)
