"""What every stacked learner does along its seed axis, whatever it learns with: the
seeds an ``active`` mask selects, the epsilon-greedy split, the check of the actions
handed to ``observe``.

In the split each seed draws from its own generator in seed order, as its learner alone
would: one uniform draw against its epsilon, then, if it explores, one action. What is
left to choose greedily is each learner's own (its network, its table), so the split
returns the rows that still need it.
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


def active_seeds(active, every: np.ndarray) -> np.ndarray:
    """The seed indices an ``active`` mask (or None: all, ``every``) selects."""
    if active is None:
        return every
    mask = np.asarray(active, dtype=bool)
    if mask.shape != every.shape:
        raise ValueError(f"active has shape {mask.shape}, expected {every.shape}")
    return np.flatnonzero(mask)


def taken_actions(actions, seeds: np.ndarray, n_seeds: int, n_actions: int) -> np.ndarray:
    """The actions of ``seeds`` (int64) out of one action per seed, each checked to be
    one of the ``n_actions``."""
    actions = np.asarray(actions)
    if actions.shape != (n_seeds,):
        raise ValueError(f"actions of shape {actions.shape}, expected ({n_seeds},)")
    taken = actions[seeds].astype(np.int64)
    bad = (taken < 0) | (taken >= n_actions)
    if bad.any():
        i = int(seeds[np.flatnonzero(bad)[0]])
        raise ValueError(f"action {actions[i]} of seed index {i} outside 0..{n_actions - 1}")
    return taken
