"""How many paired seeds a claim needs, and the smallest effect that many can detect.

The power of the two-sided paired t-test at level alpha, for a true mean difference
``effect`` whose per-seed differences have standard deviation ``sd``, is that of the
noncentral t with n - 1 degrees of freedom and noncentrality effect * sqrt(n) / sd. It is
computed exactly, as one integral over the chi-square of the sample variance: with
c the critical t and delta the noncentrality,

    power = E_V[ Phi(delta - c sqrt(V / k)) + Phi(-delta - c sqrt(V / k)) ],  V ~ chi2(k).

A family's n is the largest n its claims need at the level Holm's correction tests the
family's smallest p-value against (alpha / m): a claim found at that n is found under
the correction whatever the others do.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from statistics import NormalDist

from smca_experiments.stats import t_quantile

_NORMAL = NormalDist()
_GRID = 4000


def _over_variance(k: int, power_at: Callable[[float], float]) -> float:
    """E_V[power_at(sqrt(V / k))] for V ~ chi2(k): a test's power averaged over the
    sample variance. V / k has mean 1 and sd sqrt(2 / k): the span holds all its mass."""
    top = k + 12.0 * math.sqrt(2.0 * k) + 40.0
    step = top / _GRID
    log_norm = -(k / 2.0) * math.log(2.0) - math.lgamma(k / 2.0)
    total = 0.0
    for i in range(1, _GRID + 1):
        v = (i - 0.5) * step
        density = math.exp(log_norm + (k / 2.0 - 1.0) * math.log(v) - v / 2.0)
        total += density * power_at(math.sqrt(v / k))
    return min(1.0, total * step)


def t_power(n: int, effect: float, sd: float, alpha: float = 0.05) -> float:
    """Power of the two-sided paired t-test with ``n`` pairs."""
    if n < 2:
        raise ValueError("a paired t-test needs at least 2 pairs")
    if sd <= 0.0:
        return 1.0 if effect != 0.0 else alpha
    k = n - 1
    c = t_quantile(1.0 - alpha / 2.0, k)
    delta = abs(effect) * math.sqrt(n) / sd
    return _over_variance(
        k, lambda root: _NORMAL.cdf(delta - c * root) + _NORMAL.cdf(-delta - c * root)
    )


def one_sided_t_power(n: int, effect: float, sd: float, alpha: float = 0.05) -> float:
    """Power of the one-sided paired t-test at level ``alpha`` toward ``effect``'s side
    being positive (a negative ``effect`` lies on the other side: little power)."""
    if n < 2:
        raise ValueError("a paired t-test needs at least 2 pairs")
    if sd <= 0.0:
        return 1.0 if effect > 0.0 else 0.0
    k = n - 1
    c = t_quantile(1.0 - alpha, k)
    delta = effect * math.sqrt(n) / sd
    return _over_variance(k, lambda root: _NORMAL.cdf(delta - c * root))


def equivalence_power(
    n: int, effect: float, sd: float, margin: float, alpha: float = 0.05
) -> float:
    """A lower bound on the power of two one-sided tests (TOST) to find a true mean
    difference ``effect`` within +-``margin``: P(both reject) >= P(one) + P(other) - 1."""
    lower = one_sided_t_power(n, margin + effect, sd, alpha)
    upper = one_sided_t_power(n, margin - effect, sd, alpha)
    return max(0.0, lower + upper - 1.0)


def required_equivalence_n(
    effect: float,
    sd: float,
    margin: float,
    alpha: float = 0.05,
    power: float = 0.8,
    limit: int = 100_000,
) -> int:
    """The smallest n whose TOST has at least ``power`` (its lower bound) at ``effect``."""
    if abs(effect) >= margin:
        raise ValueError("no n shows a difference at or beyond the margin to lie within it")
    return _smallest_n(lambda n: equivalence_power(n, effect, sd, margin, alpha) >= power, limit)


def smallest_equivalence_margin(
    n: int, sd: float, alpha: float = 0.05, power: float = 0.8
) -> float:
    """The narrowest margin that ``n`` pairs show a true difference of 0 to lie within."""
    if sd <= 0.0:
        return 0.0
    return _smallest_value(lambda m: equivalence_power(n, 0.0, sd, m, alpha) >= power, sd)


def required_n(
    effect: float, sd: float, alpha: float = 0.05, power: float = 0.8, limit: int = 100_000
) -> int:
    """The smallest n whose paired t-test has at least ``power`` against ``effect``."""
    if effect == 0.0:
        raise ValueError("no n detects an effect of 0")
    return _smallest_n(lambda n: t_power(n, effect, sd, alpha) >= power, limit)


def minimal_detectable_effect(n: int, sd: float, alpha: float = 0.05, power: float = 0.8) -> float:
    """The smallest true mean difference that ``n`` pairs detect with ``power``."""
    if sd <= 0.0:
        return 0.0
    return _smallest_value(lambda effect: t_power(n, effect, sd, alpha) >= power, sd)


def _smallest_n(enough: Callable[[int], bool], limit: int) -> int:
    """The smallest n >= 2 for which ``enough`` holds (it holds for every larger n)."""
    n = 2
    while not enough(n):
        n = n * 2 if n < 16 else n + max(1, n // 8)
        if n > limit:
            raise ValueError(f"more than {limit} pairs needed")
    low = max(2, n // 2)
    while low < n:  # the smallest n in (low, n] for which it holds
        middle = (low + n) // 2
        if enough(middle):
            n = middle
        else:
            low = middle + 1
    return n


def _smallest_value(enough: Callable[[float], bool], start: float) -> float:
    """The smallest positive value for which ``enough`` holds (and for every larger one),
    by doubling from ``start`` and bisecting."""
    low, high = 0.0, start
    while not enough(high):
        high *= 2.0
    for _ in range(60):
        middle = (low + high) / 2.0
        if enough(middle):
            high = middle
        else:
            low = middle
    return high
