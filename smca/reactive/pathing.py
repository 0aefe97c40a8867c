"""Shortest steps inside the perception window, shared by every reactive agent."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from smca.core import COMPASS, MindState, Move, Percept


@dataclass(frozen=True, slots=True)
class PathMap:
    """Breadth-first distances (in moves) from the robot to every reachable window cell.

    ``first[r, c]`` is the first move of a shortest path to window cell (r, c).
    Cells of avoided kinds, blocks and robots are impassable; a cell holding a target
    may be entered (consumption happens on entry).
    """

    distance: np.ndarray
    first: np.ndarray

    @classmethod
    def build(cls, percept: Percept, avoid: frozenset[str]) -> PathMap:
        size = percept.window.shape[0]
        passable = ~(percept.blocked | percept.robots)
        for kind in avoid:
            code = percept.code(kind)
            if code >= 0:
                passable &= percept.window != code
        open_cells = passable.ravel().tolist()
        neighbours = _neighbours(size)
        centre = percept.radius * size + percept.radius
        distance = [-1] * (size * size)
        first = [0] * (size * size)
        distance[centre] = 0
        for cell, move in neighbours[centre]:
            if open_cells[cell]:
                distance[cell] = 1
                first[cell] = move
        frontier = [cell for cell, _ in neighbours[centre] if distance[cell] == 1]
        step = 1
        while frontier:
            step += 1
            nxt = []
            for cell in frontier:
                origin = first[cell]
                for other, _ in neighbours[cell]:
                    if distance[other] < 0 and open_cells[other]:
                        distance[other] = step
                        first[other] = origin
                        nxt.append(other)
            frontier = nxt
        shape = (size, size)
        return cls(
            np.array(distance, dtype=np.int16).reshape(shape),
            np.array(first, dtype=np.int8).reshape(shape),
        )

    def nearest(self, cells: np.ndarray) -> tuple[Move, int] | None:
        """First move and length of the shortest path to any of ``cells`` (window coords)."""
        if len(cells) == 0:
            return None
        dist = self.distance[cells[:, 0], cells[:, 1]]
        reachable = dist > 0
        if not reachable.any():
            return None
        index = int(np.flatnonzero(reachable)[np.argmin(dist[reachable])])
        r, c = cells[index]
        return Move(int(self.first[r, c])), int(dist[index])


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
