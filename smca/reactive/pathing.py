"""Shortest steps inside the perception window, shared by every reactive agent."""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from smca.core import COMPASS, MindState, Move, Percept


class PathMap:
    """Breadth-first distances (in moves) from the robot to every reachable window cell.

    ``first[r, c]`` is the first move of a shortest path to window cell (r, c).
    Cells of avoided kinds, blocks and robots are impassable; a cell holding a target
    may be entered (consumption happens on entry).

    The search runs one distance ring at a time and only as far as it is asked:
    :meth:`nearest` stops at the ring of its closest target, which in a crowded window
    is a few moves out, and ``distance`` / ``first`` finish the search when read.
    """

    __slots__ = ("size", "_open", "_distance", "_first", "_frontier", "_step", "_arrays")

    def __init__(self, open_cells: list[bool], size: int, radius: int) -> None:
        self.size = size
        self._open = open_cells
        centre = radius * size + radius
        self._distance = [-1] * (size * size)
        self._first = [0] * (size * size)
        self._distance[centre] = 0
        self._frontier = [centre]
        self._step = 0
        self._arrays: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def build(cls, percept: Percept, avoid: frozenset[str]) -> PathMap:
        size = percept.window.shape[0]
        passable = ~(percept.blocked | percept.robots)
        for kind in avoid:
            code = percept.code(kind)
            if code >= 0:
                passable &= percept.window != code
        return cls(passable.ravel().tolist(), size, percept.radius)

    def _ring(self) -> None:
        """Label the next distance ring (neighbours in compass order, so the first move
        recorded for a cell is the same however far the search has gone)."""
        neighbours = _neighbours(self.size)
        distance, first, open_cells = self._distance, self._first, self._open
        self._step = step = self._step + 1
        ring = []
        if step == 1:
            for cell, move in neighbours[self._frontier[0]]:
                if open_cells[cell]:
                    distance[cell] = 1
                    first[cell] = move
                    ring.append(cell)
        else:
            for cell in self._frontier:
                origin = first[cell]
                for other, _ in neighbours[cell]:
                    if distance[other] < 0 and open_cells[other]:
                        distance[other] = step
                        first[other] = origin
                        ring.append(other)
        self._frontier = ring

    def _arrays_now(self) -> tuple[np.ndarray, np.ndarray]:
        if self._arrays is None:
            while self._frontier:
                self._ring()
            shape = (self.size, self.size)
            self._arrays = (
                np.array(self._distance, dtype=np.int16).reshape(shape),
                np.array(self._first, dtype=np.int8).reshape(shape),
            )
        return self._arrays

    @property
    def distance(self) -> np.ndarray:
        """(size, size) moves to each window cell, -1 where unreachable."""
        return self._arrays_now()[0]

    @property
    def first(self) -> np.ndarray:
        """(size, size) first move code of a shortest path to each window cell."""
        return self._arrays_now()[1]

    def nearest(self, cells: np.ndarray) -> tuple[Move, int] | None:
        """First move and length of the shortest path to any of ``cells`` (window coords);
        of several at that length, the first in ``cells``."""
        if len(cells) == 0:
            return None
        return self.nearest_flat((cells[:, 0] * self.size + cells[:, 1]).tolist())

    def nearest_flat(self, cells: Sequence[int]) -> tuple[Move, int] | None:
        """:meth:`nearest` for cells given as flat (row-major) window indices."""
        distance = self._distance
        while True:
            best, best_distance = -1, 0
            for cell in cells:
                d = distance[cell]
                if d > 0 and (best < 0 or d < best_distance):
                    best, best_distance = cell, d
            # every cell within the labelled rings is final, every other one is farther
            if best >= 0:
                return Move(self._first[best]), best_distance
            if not self._frontier:
                return None
            self._ring()


@lru_cache(maxsize=16)
def _neighbours(size: int) -> tuple[tuple[tuple[int, int], ...], ...]:
    """For each flat cell of a size x size window: its (neighbour cell, move code) pairs."""
    table = []
    for r in range(size):
        for c in range(size):
            pairs = []
            for move in COMPASS:
                dr, dc = move.offset
                if 0 <= r + dr < size and 0 <= c + dc < size:
                    pairs.append(((r + dr) * size + c + dc, move.value))
            table.append(tuple(pairs))
    return tuple(table)


def path_map(percept: Percept, state: MindState, avoid: frozenset[str]) -> PathMap:
    """The cycle's path map for this avoid set, built once and cached in ``scratch``."""
    key = ("path_map", avoid)
    cached = state.scratch.get(key)
    if cached is None:
        cached = state.scratch[key] = PathMap.build(percept, avoid)
    return cached
