"""The paired sign-flip permutation test, with the interval got by inverting it.

Under "no difference" each seed's difference a - b is as likely to have come out with
the other sign, so the observed sum of differences is compared with the sums of every
one of the 2^n sign patterns (exact, for n up to :data:`EXACT_LIMIT`) or of a seeded
random sample of them (Monte Carlo beyond). The p-value counts the patterns at least as
extreme as the observed one, the observed pattern included, so it is never 0. The
interval holds every shift mu0 that the same test does not reject at its level (the
differences minus mu0 tested again), so p and interval come from one method; it lies
inside the range of the differences, so a difference of two proportions keeps an
interval inside [-1, 1].
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from smca_experiments.stats import PairedTest

EXACT_LIMIT = 20
"""Up to this many pairs every sign pattern is enumerated (2^20 sums, 8 MB)."""
RESAMPLES = 50_000
"""Random sign patterns of the Monte Carlo test beyond EXACT_LIMIT."""
SEED = 20240607
"""The Monte Carlo patterns are seeded: the same differences give the same p and interval."""
_BISECTIONS = 60


class _Null:
    """The sums of the sign-flipped differences (minus a shift), as a function of it."""

    def __init__(self, d: np.ndarray, resamples: int, seed: int) -> None:
        self.d = d
        self.n = len(d)
        self.exact = self.n <= EXACT_LIMIT
        if self.exact:
            # Each pattern's sum is 2 * (the sum over its plus signs) - the whole sum, so
            # the subset sums of the differences and of the ones are all it takes.
            self.plus = np.zeros(1)
            self.count = np.zeros(1)
            for value in d:
                self.plus = np.concatenate([self.plus, self.plus + value])
                self.count = np.concatenate([self.count, self.count + 1.0])
        else:
            rng = np.random.default_rng(seed)
            self.signs = rng.choice(np.array([-1.0, 1.0]), size=(resamples, self.n))

    def p(self, shift: float) -> float:
        x = self.d - shift
        observed = abs(float(x.sum()))
        tolerance = 1e-12 * max(float(np.abs(x).sum()), 1e-300)
        if self.exact:
            sums = 2.0 * (self.plus - shift * self.count) - float(x.sum())
            extreme = int(np.count_nonzero(np.abs(sums) >= observed - tolerance))
            return extreme / len(sums)
        sums = self.signs @ x
        extreme = int(np.count_nonzero(np.abs(sums) >= observed - tolerance))
        return (1 + extreme) / (1 + len(sums))


def sign_flip_test(
    a: Iterable[float],
    b: Iterable[float],
    confidence: float = 0.95,
    resamples: int = RESAMPLES,
    seed: int = SEED,
) -> PairedTest:
    """The two-sided paired sign-flip test of ``a`` against ``b`` (one value per seed, in
    seed order) and the interval from inverting it.

    A bound is infinite where no shift is rejected on that side (with n <= 5 even the
    most extreme pattern has p = 2 / 2^n > 0.05); else it lies within the differences'
    range, where the inversion puts it (the bisection's last bit of rounding clipped)."""
    xs, ys = [float(v) for v in a], [float(v) for v in b]
    if len(xs) != len(ys):
        raise ValueError(f"paired samples differ in length: {len(xs)} and {len(ys)}")
    if len(xs) < 2:
        raise ValueError("a paired comparison needs at least 2 seeds")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    d = np.array(xs) - np.array(ys)
    n = len(d)
    mean = float(d.mean())
    sd = float(d.std(ddof=1))
    null = _Null(d, resamples, seed)
    method = "sign-flip exact" if null.exact else "sign-flip Monte Carlo"
    if sd == 0.0:  # the same difference on every seed: nothing to test (see paired_t)
        p = 1.0 if mean == 0.0 else math.nan
        return PairedTest(mean, mean, mean, p, n, 0.0, math.nan, "deterministic")
    alpha = 1.0 - confidence
    span = float(d.max() - d.min())
    low = _bound(null, mean, float(d.min()) - span, alpha)
    high = _bound(null, mean, float(d.max()) + span, alpha)
    if math.isfinite(low):
        low = max(low, float(d.min()))
    if math.isfinite(high):
        high = min(high, float(d.max()))
    return PairedTest(mean, low, high, null.p(0.0), n, sd, mean / sd, method)


def _bound(null: _Null, inside: float, outside: float, alpha: float) -> float:
    """The shift between ``inside`` (not rejected) and ``outside`` where the test starts
    to reject at ``alpha``; infinite if ``outside`` is not rejected either."""
    if null.p(outside) > alpha:
        return math.copysign(math.inf, outside - inside)
    for _ in range(_BISECTIONS):
        middle = (inside + outside) / 2.0
        if null.p(middle) > alpha:
            inside = middle
        else:
            outside = middle
    return (inside + outside) / 2.0
