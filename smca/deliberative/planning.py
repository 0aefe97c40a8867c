"""A* over the believed map: the deliberative layer's route planner.

The search runs on the believed grid itself, 8-connected, inside the bounding box of
everything seen plus a margin of unknown cells. Blocks and bad fungus (the
``impassable`` kinds) are never entered; cells never seen may be, dearer by
``unknown_penalty``, when ``unknown_passable``. A step costs the mean of the cost of
entering its two cells (1, plus the penalty for a cell never seen), so a path's cost
is its steps plus the penalty for each unknown cell it crosses (half for the last
when it ends in one). The heuristic is the Chebyshev distance (no step costs less
than 1), so the first path found is a cheapest one.

The grid is made again only when the believed map changes (a cell first seen, a kind
or a block changed, an edge of the world found, the box grown) and serves every search
until then; a grid depends on the map alone, so equal beliefs give equal plans
(neighbours are tried in compass order, ties in the open list go to the older entry).
A grid search in place of a general graph library: keeping a graph in step with a map
that changes every cycle cost more than all the searches together.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from smca.core import MindState
from smca.deliberative.beliefs import Beliefs, Cell
from smca.deliberative.parameters import BDIParameters


@dataclass(frozen=True, slots=True)
class Plan:
    """A route: the cells from start to goal (both included) and its cost."""

    cells: tuple[Cell, ...]
    cost: float

    @property
    def steps(self) -> int:
        return len(self.cells) - 1


@dataclass(frozen=True, eq=False)
class PlanningGrid:
    """The believed map as a search space over ``box`` (top, left, bottom, right).

    ``open_`` and ``unknown`` are (rows, cols) masks of the box: cells believed
    passable, and cells never seen that may lie inside the world. The search works on
    flat sequences (``usable``: one byte per cell, 1 where it may be entered) with a
    ring of unusable cells around the box, so a neighbour never needs a bounds check.
    """

    box: tuple[int, int, int, int]
    open_: np.ndarray
    unknown: np.ndarray
    usable: bytes
    enter: list[float]
    width: int

    @classmethod
    def build(cls, beliefs: Beliefs, params: BDIParameters, box) -> PlanningGrid:
        open_, unknown = beliefs.open_and_unknown(*box, impassable=params.impassable)
        usable = open_ | unknown if params.unknown_passable else open_
        enter = 1.0 + params.unknown_penalty * unknown
        for array in (open_, unknown):
            array.setflags(write=False)
        rows, cols = usable.shape
        ringed = np.zeros((rows + 2, cols + 2), dtype=bool)
        ringed[1:-1, 1:-1] = usable
        costs = np.ones((rows + 2, cols + 2))
        costs[1:-1, 1:-1] = enter
        return cls(box, open_, unknown, ringed.tobytes(), costs.ravel().tolist(), cols + 2)

    def index(self, cell: Cell) -> int | None:
        """The flat index of ``cell``, ``None`` outside the box."""
        top, left, bottom, right = self.box
        if not (top <= cell[0] <= bottom and left <= cell[1] <= right):
            return None
        return (cell[0] - top + 1) * self.width + cell[1] - left + 1

    def cell(self, index: int) -> Cell:
        row, col = divmod(index, self.width)
        return self.box[0] + row - 1, self.box[1] + col - 1

    def search(self, start: int, goal: int) -> tuple[list[int], float] | None:
        """A cheapest path of flat indices from ``start`` to ``goal``, and its cost."""
        enter, width = self.enter, self.width
        free = bytearray(self.usable)  # usable and not yet expanded
        goal_row, goal_col = divmod(goal, width)
        steps = (-width, 1 - width, 1, width + 1, width, width - 1, -1, -width - 1)
        push, pop = heapq.heappush, heapq.heappop
        tie = 0
        start_row, start_col = divmod(start, width)
        frontier = [
            (float(max(abs(start_row - goal_row), abs(start_col - goal_col))), 0, start, 0.0, -1)
        ]
        best = {start: 0.0}
        parent: dict[int, int] = {}
        while frontier:
            _, _, node, cost, came_from = pop(frontier)
            if node in parent:
                continue
            parent[node] = came_from
            free[node] = 0
            if node == goal:
                path = [node]
                while came_from >= 0:
                    path.append(came_from)
                    came_from = parent[came_from]
                path.reverse()
                return path, cost
            here = enter[node]
            for step in steps:
                other = node + step
                if not free[other]:
                    continue
                reached = cost + (here + enter[other]) * 0.5
                known = best.get(other)
                if known is not None and known <= reached:
                    continue
                best[other] = reached
                row, col = divmod(other, width)
                dr = row - goal_row if row >= goal_row else goal_row - row
                dc = col - goal_col if col >= goal_col else goal_col - col
                push(frontier, (reached + (dr if dr > dc else dc), tie, other, reached, node))
                tie += 1
        return None


PLANNING_CELL_BYTES = 128
"""Bytes a cell of the planning grid may take: its masks and entry costs (a Python float
in a list), and the search's frontier, costs and parents when it expands the cell."""


def planning_bytes(params: BDIParameters, rows: int, cols: int) -> int:
    """The most a planning grid over a ``rows`` x ``cols`` world can take: the whole map
    seen, plus ``margin`` unknown cells on every side, plus the search's ring."""
    margin = params.margin if params.unknown_passable else 0
    return (rows + 2 * margin + 2) * (cols + 2 * margin + 2) * PLANNING_CELL_BYTES


class Planner:
    """Plans routes over one mind's beliefs; one grid per change of the believed map."""

    def __init__(self) -> None:
        self._grid: PlanningGrid | None = None
        self._key: tuple | None = None
        self.builds = 0
        """How many grids were made (at most one per revision of the beliefs)."""
        self.searches = 0
        """How many A* searches ran."""

    def box(self, beliefs: Beliefs, params: BDIParameters) -> tuple[int, int, int, int]:
        """(top, left, bottom, right) the search covers: the known map plus a margin."""
        bounds = beliefs.bounds()
        if bounds is None:
            r, c = beliefs.position
            bounds = (r, c, r, c)
        m = params.margin if params.unknown_passable else 0
        return bounds[0] - m, bounds[1] - m, bounds[2] + m, bounds[3] + m

    def grid(self, beliefs: Beliefs, params: BDIParameters) -> PlanningGrid:
        """The search grid of the current beliefs (made again only when the map or the box
        has changed)."""
        box = self.box(beliefs, params)
        key = (
            beliefs,  # by identity: a copy of the mind keys on its own copy of the beliefs
            beliefs.map_version,
            box,
            params.impassable,
            params.unknown_passable,
            params.unknown_penalty,
        )
        if self._grid is None or key != self._key:
            self._grid = PlanningGrid.build(beliefs, params, box)
            self._key = key
            self.builds += 1
        return self._grid

    def plan(
        self, beliefs: Beliefs, params: BDIParameters, goal: Cell, start: Cell | None = None
    ) -> Plan | None:
        """The cheapest route from ``start`` (the robot) to ``goal``, or ``None``."""
        start = beliefs.position if start is None else start
        if start == goal:
            return Plan((start,), 0.0)
        grid = self.grid(beliefs, params)
        source, target = grid.index(start), grid.index(goal)
        if source is None or target is None:
            return None
        if not (grid.usable[source] and grid.usable[target]):
            return None
        self.searches += 1
        found = grid.search(source, target)
        if found is None:
            return None
        path, cost = found
        top, left, width = grid.box[0] - 1, grid.box[1] - 1, grid.width
        return Plan(tuple((top + i // width, left + i % width) for i in path), float(cost))


def path_cost(cells: tuple[Cell, ...], beliefs: Beliefs, params: BDIParameters) -> float:
    """The planner's cost of following ``cells`` under the current beliefs."""
    enter = [1.0 + (0.0 if beliefs.known(c) else params.unknown_penalty) for c in cells]
    return float(sum((a + b) / 2.0 for a, b in zip(enter[:-1], enter[1:], strict=True)))


PLANNER_KEY = "bdi_planner"
"""Where a mind keeps its :class:`Planner` in ``state.memory``."""


def mind_planner(state: MindState) -> Planner:
    """The mind's planner (one per episode, shared by its BDI agents)."""
    planner = state.memory.get(PLANNER_KEY)
    if planner is None:
        planner = state.memory[PLANNER_KEY] = Planner()
    return planner
