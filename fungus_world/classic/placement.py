"""Finding cells for new items and robots.

Two ways on purpose: :func:`free_cells` scans the whole grid and is for reset only;
:func:`sample_free_cells` tries a few random cells per item, so respawning during a
run costs O(items), whatever the size of the grid.
"""

from __future__ import annotations

import numpy as np

EMPTY_CODE = 0
NO_ROBOT = -1


def free_cells(cells: np.ndarray, occupancy: np.ndarray) -> np.ndarray:
    """Flat indices of every empty cell without a robot (a full-grid scan)."""
    return np.flatnonzero((cells == EMPTY_CODE) & (occupancy == NO_ROBOT))


def sample_free_cells(
    rng: np.random.Generator,
    cells: np.ndarray,
    occupancy: np.ndarray,
    n: int,
    attempts: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Distinct empty, unoccupied cells for up to ``n`` items, found by rejection.

    Each item tries ``attempts`` uniform random cells and takes the first free one; an
    item whose tries all fail (or whose cell an earlier item took) is dropped.
    ``cells`` and ``occupancy`` are grids of one shape (unpadded views are fine).

    Returns:
        ``(where, items)``: (j, 2) row/column of each placed item and (j,) the index
        (0..n-1, ascending) of the item placed there.
    """
    if n <= 0:
        return np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.int64)
    rows, cols = cells.shape
    tries = rng.integers(0, rows * cols, size=(n, attempts))
    return _first_free_tries(tries, cells, occupancy)


def sample_free_among(
    rng: np.random.Generator,
    cells: np.ndarray,
    occupancy: np.ndarray,
    candidates: np.ndarray,
    n: int,
    attempts: int,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sample_free_cells` with the tries drawn from ``candidates`` (flat indices
    of ``cells``) instead of the whole grid: respawning inside patches."""
    if n <= 0 or candidates.size == 0:
        return np.empty((0, 2), dtype=np.int64), np.empty(0, dtype=np.int64)
    tries = candidates[rng.integers(0, candidates.size, size=(n, attempts))]
    return _first_free_tries(tries, cells, occupancy)


def _first_free_tries(
    tries: np.ndarray, cells: np.ndarray, occupancy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each item's first try (flat indices, (n, attempts)) that lands on a free cell,
    keeping only the first item at any cell: ``(where, items)`` as the samplers return."""
    cols = cells.shape[1]
    r, c = np.divmod(tries, cols)
    free = (cells[r, c] == EMPTY_CODE) & (occupancy[r, c] == NO_ROBOT)
    items = free.any(axis=1).nonzero()[0]
    picked = tries[items, free[items].argmax(axis=1)]
    first = _first_of_each(picked)
    return np.stack(np.divmod(picked[first], cols), axis=1), items[first]


def patch_cells(shape: tuple[int, int], centres: np.ndarray, radius: int) -> np.ndarray:
    """Flat indices of every cell within Chebyshev ``radius`` of one of ``centres``."""
    rows, cols = shape
    mask = np.zeros(shape, dtype=bool)
    for r, c in np.asarray(centres, dtype=np.int64).reshape(-1, 2).tolist():
        mask[max(r - radius, 0) : r + radius + 1, max(c - radius, 0) : c + radius + 1] = True
    return np.flatnonzero(mask)


def _first_of_each(values: np.ndarray) -> np.ndarray:
    """Ascending positions of the first occurrence of each distinct value."""
    if values.size <= 32:  # a handful per cycle: a dict beats sorting
        seen: dict[int, int] = {}
        for position, value in enumerate(values.tolist()):
            seen.setdefault(value, position)
        return np.fromiter(seen.values(), dtype=np.int64, count=len(seen))
    _, first = np.unique(values, return_index=True)
    first.sort()
    return first
