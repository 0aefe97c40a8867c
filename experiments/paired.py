"""Paired comparisons over seeds, with the interval that fits each metric.

Each seed gives one difference ``upper - lower``; what is reported is their mean, a 95%
interval for it and the paired t-test's two-sided p-value for "no difference". The
statistics are :mod:`smca_experiments.stats`'s; this module only picks the interval:

- ``"t"``: Student-t on the differences, for an unbounded mean (life in cycles);
- ``"bootstrap"``: the percentile bootstrap of the mean difference, for a proportion
  (efficiency). Its bounds are means of resampled differences, so they never leave the
  range the differences can take ([-1, 1] for two proportions), unlike a t interval.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Literal

from smca_experiments.stats import bootstrap_mean_interval, paired_t

IntervalKind = Literal["t", "bootstrap"]
BOOTSTRAP_SEED = 20240607
"""The bootstrap is seeded: the same differences give the same interval."""


@dataclass(frozen=True)
class PairedDifference:
    """Mean of ``upper - lower`` over paired seeds, its interval and the paired p-value."""

    diff: float
    low: float
    high: float
    p: float
    n: int
    interval: str

    def as_dict(self) -> dict[str, float | int | str]:
        return asdict(self)


def paired_difference(
    upper: Sequence[float],
    lower: Sequence[float],
    interval: IntervalKind = "t",
    confidence: float = 0.95,
) -> PairedDifference:
    """The paired difference of two arms measured on the same seeds, in the same order."""
    if len(upper) != len(lower):
        raise ValueError(f"paired arms need equal lengths, got {len(upper)} and {len(lower)}")
    if len(upper) < 2:
        raise ValueError("a paired comparison needs at least 2 seeds")
    if interval not in ("t", "bootstrap"):
        raise ValueError(f"interval must be 't' or 'bootstrap', got {interval!r}")
    test = paired_t(upper, lower, confidence)
    low, high = test.low, test.high
    if interval == "bootstrap":
        differences = [float(a) - float(b) for a, b in zip(upper, lower, strict=True)]
        boot = bootstrap_mean_interval(differences, confidence, seed=BOOTSTRAP_SEED)
        low, high = boot.low, boot.high
    return PairedDifference(test.diff, low, high, test.p, test.n, interval)


def proportion_interval(values: Sequence[float], confidence: float = 0.95) -> dict[str, float]:
    """Mean of per-seed proportions with its percentile bootstrap interval (inside [0, 1])."""
    data = [float(value) for value in values]
    if any(not 0.0 <= value <= 1.0 for value in data):
        raise ValueError("a proportion lies in [0, 1]")
    boot = bootstrap_mean_interval(data, confidence, seed=BOOTSTRAP_SEED)
    return {"mean": boot.mean, "low": boot.low, "high": boot.high, "n": boot.n}
