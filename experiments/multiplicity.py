"""Corrections for testing a family of claims at once: Holm's, and Benjamini-Hochberg's.

A family of m tests read at alpha each finds something somewhere by chance; Holm's
step-down correction keeps the chance of any false claim in the family at alpha (the
registry's correction), and the Benjamini-Hochberg q-value, reported beside it, bounds the
expected share of false claims among those kept. Both take the raw p-values of one family
and return adjusted ones in the same order. A NaN p (a test that could not be made) stays
NaN and is not counted in m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def _order(p_values: Sequence[float]) -> tuple[list[float], list[int]]:
    values = [float(p) for p in p_values]
    for p in values:
        if not (math.isnan(p) or 0.0 <= p <= 1.0):
            raise ValueError(f"a p-value lies in [0, 1], got {p}")
    kept = [i for i, p in enumerate(values) if not math.isnan(p)]
    kept.sort(key=lambda i: values[i])  # stable: ties keep their order
    return values, kept


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm-adjusted p-values: the k-th smallest times (m - k + 1), made non-decreasing
    in that order, at most 1."""
    values, order = _order(p_values)
    m = len(order)
    out = [math.nan] * len(values)
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (m - rank) * values[index]))
        out[index] = running
    return out


def benjamini_hochberg(p_values: Sequence[float]) -> list[float]:
    """Benjamini-Hochberg q-values: the k-th smallest times m / k, made non-increasing
    from the largest down, at most 1."""
    values, order = _order(p_values)
    m = len(order)
    out = [math.nan] * len(values)
    running = 1.0
    for rank in range(m - 1, -1, -1):
        index = order[rank]
        running = min(running, m * values[index] / (rank + 1))
        out[index] = running
    return out
