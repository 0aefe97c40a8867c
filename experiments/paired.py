"""Paired comparisons over seeds: the difference of two arms run on the same seeds.

Each seed gives one difference ``upper - lower``; what is reported is their mean, a 95%
interval for it and a two-sided p-value for "no difference". The interval fits the
metric:

- ``"t"``: Student-t on the differences, for an unbounded mean (life in cycles);
- ``"bootstrap"``: the percentile bootstrap of the mean difference, for a proportion
  (efficiency). Its bounds are means of resampled differences, so they never leave the
  range the differences can take ([-1, 1] for two proportions), unlike a t interval.

The p-value is the paired t-test's in both cases (the differences' mean over their
standard error, n - 1 degrees of freedom). With every difference equal the standard error
is 0: the interval is that one value, and p is 1 when it is 0 and 0 otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from experiments.stats import mean_ci, t_cdf

IntervalKind = Literal["t", "bootstrap"]
BOOTSTRAP_RESAMPLES = 10_000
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
    d = np.asarray(upper, dtype=np.float64) - np.asarray(lower, dtype=np.float64)
    n = d.size
    mean = math.fsum(d.tolist()) / n
    p = paired_p_value(d.tolist())
    if interval == "t":
        ci = mean_ci(d.tolist(), confidence)
        low, high = (mean, mean) if math.isnan(ci.low) or ci.half_width == 0 else (ci.low, ci.high)
    elif interval == "bootstrap":
        low, high = bootstrap_interval(d, confidence)
    else:
        raise ValueError(f"interval must be 't' or 'bootstrap', got {interval!r}")
    return PairedDifference(mean, low, high, p, n, interval)


def paired_p_value(differences: Sequence[float]) -> float:
    """Two-sided p of the paired t-test that the mean difference is 0."""
    n = len(differences)
    mean = math.fsum(differences) / n
    variance = math.fsum((x - mean) ** 2 for x in differences) / (n - 1)
    if variance <= 1e-300:
        return 1.0 if mean == 0.0 else 0.0
    t = mean / math.sqrt(variance / n)
    return min(1.0, 2.0 * (1.0 - t_cdf(abs(t), n - 1)))


def bootstrap_interval(
    values: np.ndarray | Sequence[float],
    confidence: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (seeded, so repeatable)."""
    data = np.asarray(values, dtype=np.float64)
    if data.size == 0:
        raise ValueError("the bootstrap needs at least one value")
    if np.all(data == data[0]):
        return float(data[0]), float(data[0])
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, data.size, size=(resamples, data.size))
    means = data[picks].mean(axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(low), float(high)


def proportion_interval(values: Sequence[float], confidence: float = 0.95) -> dict[str, float]:
    """Mean of per-seed proportions with its percentile bootstrap interval (inside [0, 1])."""
    data = np.asarray(values, dtype=np.float64)
    if np.any((data < 0) | (data > 1)):
        raise ValueError("a proportion lies in [0, 1]")
    low, high = bootstrap_interval(data, confidence)
    return {"mean": float(data.mean()), "low": low, "high": high, "n": int(data.size)}
