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
from statistics import NormalDist

from smca_experiments.stats import t_quantile

_NORMAL = NormalDist()
_GRID = 4000


def t_power(n: int, effect: float, sd: float, alpha: float = 0.05) -> float:
    """Power of the two-sided paired t-test with ``n`` pairs."""
    if n < 2:
        raise ValueError("a paired t-test needs at least 2 pairs")
    if sd <= 0.0:
        return 1.0 if effect != 0.0 else alpha
    k = n - 1
    c = t_quantile(1.0 - alpha / 2.0, k)
    delta = abs(effect) * math.sqrt(n) / sd
    # V / k has mean 1 and sd sqrt(2 / k): integrate over a span that holds all its mass.
    top = k + 12.0 * math.sqrt(2.0 * k) + 40.0
    step = top / _GRID
    log_norm = -(k / 2.0) * math.log(2.0) - math.lgamma(k / 2.0)
    total = 0.0
    for i in range(1, _GRID + 1):
        v = (i - 0.5) * step
        density = math.exp(log_norm + (k / 2.0 - 1.0) * math.log(v) - v / 2.0)
        scale = c * math.sqrt(v / k)
        total += density * (_NORMAL.cdf(delta - scale) + _NORMAL.cdf(-delta - scale))
    return min(1.0, total * step)


def required_n(
    effect: float, sd: float, alpha: float = 0.05, power: float = 0.8, limit: int = 100_000
) -> int:
    """The smallest n whose paired t-test has at least ``power`` against ``effect``."""
    if effect == 0.0:
        raise ValueError("no n detects an effect of 0")
    n = 2
    while t_power(n, effect, sd, alpha) < power:
        n = n * 2 if n < 16 else n + max(1, n // 8)
        if n > limit:
            raise ValueError(f"more than {limit} pairs needed")
    low = max(2, n // 2)
    while low < n:  # the smallest n in (low, n] with enough power
        middle = (low + n) // 2
        if t_power(middle, effect, sd, alpha) >= power:
            n = middle
        else:
            low = middle + 1
    return n


def minimal_detectable_effect(n: int, sd: float, alpha: float = 0.05, power: float = 0.8) -> float:
    """The smallest true mean difference that ``n`` pairs detect with ``power``."""
    if sd <= 0.0:
        return 0.0
    low, high = 0.0, sd
    while t_power(n, high, sd, alpha) < power:
        high *= 2.0
    for _ in range(60):
        middle = (low + high) / 2.0
        if t_power(n, middle, sd, alpha) < power:
            low = middle
        else:
            high = middle
    return high
