"""Paired comparisons over seeds: one method gives both the interval and the p-value.

Each seed gives one difference ``upper - lower``; what is reported is their mean, a 95%
interval for it and the two-sided p-value for "no difference", both from one method:

- ``"t"`` (the default): the paired Student-t test and its interval;
- ``"sign-flip"``: the paired sign-flip permutation test (exact up to 20 seeds, seeded
  Monte Carlo beyond) and the interval got by inverting it, which stays inside the range
  of the differences ([-1, 1] for two proportions). See
  :mod:`smca_experiments.signflip`.

An interval from one method beside a p from another can disagree (a bootstrap interval
excluding 0 beside a t-test's p = 0.063): that is why there is no mixing here. A
difference that is the same on every seed is reported as deterministic, not as a test.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Literal

from smca_experiments.stats import bootstrap_mean_interval, paired_t

Method = Literal["t", "sign-flip"]
METHODS: tuple[str, ...] = ("t", "sign-flip")
BOOTSTRAP_SEED = 20240607
"""The bootstrap of one arm's proportion is seeded: the same values give the same interval."""

DESCRIPTIONS = {
    "t": "paired Student-t 95% interval and two-sided paired t-test",
    "sign-flip": "paired sign-flip permutation test (exact for n <= 20, seeded Monte Carlo "
    "beyond) and the 95% interval that inverts it",
}


@dataclass(frozen=True)
class PairedDifference:
    """Mean of ``upper - lower`` over paired seeds, its interval and p, from ``method``
    (``"t"``, ``"sign-flip exact"``, ``"sign-flip Monte Carlo"`` or ``"deterministic"``);
    ``interval`` is the method asked for."""

    diff: float
    low: float
    high: float
    p: float
    n: int
    sd: float
    d_z: float
    method: str
    interval: str

    def as_dict(self) -> dict[str, float | int | str | None]:
        """As JSON values: an infinite or undefined number becomes None."""
        return {
            key: (None if isinstance(value, float) and not math.isfinite(value) else value)
            for key, value in asdict(self).items()
        }


def paired_difference(
    upper: Sequence[float],
    lower: Sequence[float],
    method: Method = "t",
    confidence: float = 0.95,
) -> PairedDifference:
    """The paired difference of two arms measured on the same seeds, in the same order."""
    if len(upper) != len(lower):
        raise ValueError(f"paired arms need equal lengths, got {len(upper)} and {len(lower)}")
    if len(upper) < 2:
        raise ValueError("a paired comparison needs at least 2 seeds")
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if method == "t":
        test = paired_t(upper, lower, confidence)
    else:
        from smca_experiments.signflip import sign_flip_test

        test = sign_flip_test(upper, lower, confidence)
    return PairedDifference(
        test.diff, test.low, test.high, test.p, test.n, test.sd, test.d_z, test.method, method
    )


def proportion_interval(values: Sequence[float], confidence: float = 0.95) -> dict[str, float]:
    """Mean of per-seed proportions with its percentile bootstrap interval (inside [0, 1])."""
    data = [float(value) for value in values]
    if any(not 0.0 <= value <= 1.0 for value in data):
        raise ValueError("a proportion lies in [0, 1]")
    boot = bootstrap_mean_interval(data, confidence, seed=BOOTSTRAP_SEED)
    return {"mean": boot.mean, "low": boot.low, "high": boot.high, "n": boot.n}


def equivalence_p(
    upper: Sequence[float], lower: Sequence[float], margin: float, method: Method = "t"
) -> float:
    """Two one-sided tests (TOST) of "the mean difference lies within +-``margin``": the
    larger of the one-sided p-values that it lies above -margin and below +margin, each
    from ``method`` on the differences shifted by the margin. Both methods' null
    distributions are symmetric, so a one-sided p is half the two-sided one where the
    shifted mean lies on the claimed side, else one minus that half. NaN where every
    seed gives the same difference (no test: whether it lies within the margin decides).
    """
    if not margin > 0.0:
        raise ValueError(f"an equivalence margin is positive, got {margin}")
    d = [float(u) - float(v) for u, v in zip(upper, lower, strict=True)]
    zeros = [0.0] * len(d)
    one_sided = []
    for shift, side in ((-margin, 1.0), (margin, -1.0)):
        test = paired_difference([x - shift for x in d], zeros, method)
        if test.method == "deterministic":
            return math.nan
        half = test.p / 2.0
        one_sided.append(half if side * test.diff > 0.0 else 1.0 - half)
    return max(one_sided)
