"""The epsilon-greedy split of a stack's seeds, shared by every stacked learner.

Each seed draws from its own generator in seed order, as its learner alone would: one
uniform draw against its epsilon, then, if it explores, one action. What is left to
choose greedily is each learner's own (its network, its table), so the split returns
the rows that still need it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def explore(
    rngs: Sequence[np.random.Generator],
    seeds: Sequence[int],
    epsilons: Sequence[float],
    n_actions: int,
    actions: np.ndarray,
) -> np.ndarray:
    """Write each exploring seed's random action into ``actions`` (indexed by seed);
    the positions in ``seeds`` of those that act greedily."""
    greedy = []
    for row, (i, epsilon) in enumerate(zip(seeds, epsilons, strict=True)):
        rng = rngs[i]
        if rng.random() < epsilon:
            actions[i] = rng.integers(n_actions)
        else:
            greedy.append(row)
    return np.asarray(greedy, dtype=np.int64)
