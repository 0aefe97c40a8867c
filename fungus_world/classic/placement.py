"""Finding cells for new items and robots.

:class:`WorldPlacement` is the world's part that uses them. Two ways on purpose:
:func:`free_cells` scans the whole grid and is for reset only;
:func:`sample_free_cells` tries a few random cells per item, so respawning during a
run costs O(items), whatever the size of the grid.
"""

from __future__ import annotations

import numpy as np

EMPTY_CODE = 0
NO_ROBOT = -1

SpawnDraw = tuple[np.ndarray, np.ndarray]
"""Items drawn to respawn: their codes (n,) and each one's tries (n, attempts), flat
cells of the unpadded grid."""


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


class WorldPlacement:
    """The classic world's placement: patch centres, shifts, respawned items and revived
    robots, all drawn from the world's one generator. A part of
    :class:`~fungus_world.classic.world.FungusWorld`, on its grids and its generator."""

    # -- patches and shifts -----------------------------------------------------------

    def _draw_patches(self) -> None:
        """New patch centres at random free cells, and the cells they cover.

        In a world too full for that (a shift that moves a kind when items cover the
        ground) the centres may lie under items or robots: a patch is ground to grow on,
        and without one a clustered kind would grow anywhere."""
        cfg = self.config
        free = free_cells(self._cells_in, self._occupancy_in)
        if free.size < cfg.clusters:
            free = np.flatnonzero(~self.table.blocks[self._cells_in])
        chosen = self._rng.choice(free, size=min(cfg.clusters, free.size), replace=False)
        self._patch_centres = np.stack(np.divmod(chosen, cfg.cols), axis=1).astype(np.int64)
        self._patch = patch_cells(cfg.shape, self._patch_centres, cfg.cluster_radius)

    def _place_clustered(self, codes: np.ndarray) -> np.ndarray:
        """Reset in a clustered world: patch centres, the clustered items inside the
        patches (any the patches cannot hold go anywhere), the rest and the robots at
        random free cells. Returns the robots' cells."""
        rng, cols = self._rng, self.config.cols
        self._draw_patches()
        patched = self._patched[codes]
        overflow = self._put_in_patches(codes[patched])
        rest = np.concatenate([codes[~patched], overflow])
        free = free_cells(self._cells_in, self._occupancy_in)
        chosen = rng.choice(free, size=rest.size + self.config.robots, replace=False)
        self._put(chosen[: rest.size], rest)
        return np.stack(np.divmod(chosen[rest.size :], cols), axis=1).astype(np.int64)

    def _put(self, flat: np.ndarray, codes: np.ndarray) -> None:
        """Write ``codes`` at the (unpadded) flat cells ``flat``."""
        r, c = np.divmod(flat, self.config.cols)
        self._cells_in[r, c] = codes

    def _put_in_patches(self, codes: np.ndarray) -> np.ndarray:
        """Place ``codes`` at distinct free patch cells; returns those there was no room for."""
        r, c = np.divmod(self._patch, self.config.cols)
        free = (self._cells_in[r, c] == EMPTY_CODE) & (self._occupancy_in[r, c] == NO_ROBOT)
        room = self._patch[free]
        n = min(codes.size, room.size)
        self._put(self._rng.choice(room, size=n, replace=False), codes[:n])
        return codes[n:]

    def _apply_shifts(self) -> None:
        """Every shift whose cycle has come (see :class:`WorldShift`)."""
        shifts = self.config.shifts
        while self._next_shift < len(shifts) and shifts[self._next_shift].cycle <= self.cycle:
            shift = shifts[self._next_shift]
            self._next_shift += 1
            if shift.food_regrowth is not None:
                rates = self.config.respawn_rates(food_regrowth=shift.food_regrowth)
                names = self.table.names
                self._spawn_rates = [rates[names[code]] for code in self._spawning.tolist()]
            if shift.relocate:
                self._relocate([self.table.legend[name] for name in shift.relocate])

    def _relocate(self, moving: list[int]) -> None:
        """Take every item of the ``moving`` codes off the grid and place it afresh."""
        rows, cols = np.nonzero(np.isin(self._cells_in, moving))
        codes = self._cells_in[rows, cols].copy()
        self._cells_in[rows, cols] = EMPTY_CODE
        if self.config.clusters:
            self._draw_patches()
        patched = self._patched[codes]
        rest = np.concatenate([codes[~patched], self._put_in_patches(codes[patched])])
        free = free_cells(self._cells_in, self._occupancy_in)
        n = min(rest.size, free.size)
        self._put(self._rng.choice(free, size=n, replace=False), rest[:n])
        if n < rest.size:
            self._recorder.withdrawn(rest[n:])

    @property
    def patch_centres(self) -> np.ndarray:
        """(n, 2) centres of the patches the clustered kinds grow in (empty: uniform)."""
        return self._patch_centres.copy()

    @property
    def respawn_rates(self) -> dict[str, float]:
        """Expected new items per cycle of each kind now (shifts change them)."""
        names = self.table.names
        rates = dict.fromkeys(names[1:-1], 0.0)
        for code, rate in zip(self._spawning.tolist(), self._spawn_rates, strict=True):
            rates[names[code]] = rate
        return rates

    def _respawn_items(self) -> None:
        """New items of each respawning kind: a Poisson count, placed by rejection
        (inside the patches for clustered kinds)."""
        for drawn in self._respawn_draws():
            if drawn is None:
                continue
            codes, tries = drawn
            where, items = _first_free_tries(tries, self._cells_in, self._occupancy_in)
            codes = codes[items]
            self._cells_in[where[:, 0], where[:, 1]] = codes
            self._recorder.respawned(codes)

    def _respawn_draws(self) -> tuple[SpawnDraw | None, SpawnDraw | None]:
        """This cycle's new items as drawn from the world's generator, before any is
        placed: the clustered kinds' (tries inside the patches), then the others'; each
        ``(codes, tries)`` with (n, attempts) tries as flat cells of the unpadded grid,
        or ``None`` for no items. The draws do not depend on the grid, so a caller may
        draw first and place later (:class:`~fungus_world.classic.stack.WorldStack`
        places every world's at once), as long as the clustered ones go down first."""
        if self._spawning.size == 0:
            return None, None
        # One scalar draw per kind: the numbers an array draw makes, at a fifth of its cost.
        rng = self._rng
        poisson = rng.poisson
        counts = [poisson(rate) for rate in self._spawn_rates]
        if sum(counts) == 0:
            return None, None
        codes = np.repeat(self._spawning, counts)
        attempts = self.config.respawn_attempts
        clustered = None
        if self._patch.size:
            patched = self._patched[codes]
            inside = codes[patched]
            if inside.size:
                cells = self._patch[rng.integers(0, self._patch.size, size=(inside.size, attempts))]
                clustered = (inside, cells)
            codes = codes[~patched]
        if codes.size == 0:
            return clustered, None
        rows, cols = self.config.shape
        return clustered, (codes, rng.integers(0, rows * cols, size=(codes.size, attempts)))

    def _revive(self) -> None:
        """Dead robots come back with start energy at random free cells (when found)."""
        dead = np.flatnonzero(~self._alive)
        if dead.size == 0:
            return
        where, items = sample_free_cells(
            self._rng,
            self._cells_in,
            self._occupancy_in,
            dead.size,
            self.config.respawn_attempts,
        )
        back = dead[items]
        self._pos[back] = where
        self._flat[back] = self._flat_of(where)
        self._occupancy_flat[self._flat[back]] = back
        self._energy[back] = self.config.energy_start
        self._diseased[back] = False
        self._alive[back] = True
        self._living = self._alive.nonzero()[0]
