"""Shortest steps inside the perception window, shared by every reactive agent."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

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
        centre = percept.radius
        distance = np.full((size, size), -1, dtype=np.int16)
        first = np.zeros((size, size), dtype=np.int8)
        distance[centre, centre] = 0
        queue = deque([(centre, centre)])
        while queue:
            r, c = queue.popleft()
            d = distance[r, c]
            for move in COMPASS:
                dr, dc = move.offset
                nr, nc = r + dr, c + dc
                if 0 <= nr < size and 0 <= nc < size and distance[nr, nc] < 0 and passable[nr, nc]:
                    distance[nr, nc] = d + 1
                    first[nr, nc] = move.value if d == 0 else first[r, c]
                    queue.append((nr, nc))
        return cls(distance, first)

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


def path_map(percept: Percept, state: MindState, avoid: frozenset[str]) -> PathMap:
    """The cycle's path map for this avoid set, built once and cached in ``scratch``."""
    key = ("path_map", avoid)
    cached = state.scratch.get(key)
    if cached is None:
        cached = state.scratch[key] = PathMap.build(percept, avoid)
    return cached
