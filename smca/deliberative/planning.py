"""A* over the believed map: the deliberative layer's route planner.

The graph is 8-connected over the cells believed passable, inside the bounding box of
everything seen plus a margin of unknown cells. Blocks and bad fungus (the
``impassable`` kinds) are never nodes; cells never seen are nodes, dearer by
``unknown_penalty``, when ``unknown_passable``. The graph is kept between cycles and
only the cells whose passability changed (a new block or bad fungus, a newly seen
cell) are re-linked; an item eaten or collected changes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from smca.core import MindState
from smca.deliberative.beliefs import Beliefs, Cell
from smca.deliberative.parameters import BDIParameters
from smca.deliberative.utility import chebyshev

_STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))
"""Half of the 8 neighbour offsets; the other half are the same undirected edges."""


@dataclass(frozen=True, slots=True)
class Plan:
    """A route: the cells from start to goal (both included) and its cost."""

    cells: tuple[Cell, ...]
    cost: float

    @property
    def steps(self) -> int:
        return len(self.cells) - 1


class Planner:
    """Plans routes over one mind's beliefs, keeping the graph between cycles."""

    def __init__(self) -> None:
        self._graph: nx.Graph | None = None
        self._key: tuple | None = None
        self._box: tuple[int, int, int, int] | None = None
        self._layout: np.ndarray | None = None
        self.builds = 0
        """How many times the graph was built from scratch; for tests and monitoring."""
        self.updates = 0
        """How many times the graph was updated in place (cells whose passability changed)."""

    def box(self, beliefs: Beliefs, params: BDIParameters) -> tuple[int, int, int, int]:
        """(top, left, bottom, right) the graph covers: the known map plus a margin."""
        bounds = beliefs.bounds()
        if bounds is None:
            r, c = beliefs.position
            bounds = (r, c, r, c)
        m = params.margin if params.unknown_passable else 0
        return bounds[0] - m, bounds[1] - m, bounds[2] + m, bounds[3] + m

    def graph(self, beliefs: Beliefs, params: BDIParameters) -> nx.Graph:
        """The planning graph for the current beliefs.

        Kept between cycles: only the cells whose passability changed (newly seen,
        a block or bad fungus appeared or went) are re-linked; items eaten or collected
        change nothing. Built from scratch when the planning parameters change.
        """
        box = self.box(beliefs, params)
        open_, unknown = beliefs.open_and_unknown(*box, impassable=params.impassable)
        usable = open_ | unknown if params.unknown_passable else open_
        layout = np.where(open_, 1, np.where(usable, 2, 0)).astype(np.int8)
        key = (params.impassable, params.unknown_passable, params.unknown_penalty)
        previous = self._previous_layout(box) if key == self._key else None
        if previous is None:
            self._graph = _build(box, usable, unknown, params.unknown_penalty)
            self.builds += 1
        else:
            changed = np.argwhere(previous != layout)
            if len(changed):
                _relink(self._graph, box, layout, changed, params.unknown_penalty)
                self.updates += 1
        self._key, self._box, self._layout = key, box, layout
        return self._graph

    def _previous_layout(self, box: tuple[int, int, int, int]) -> np.ndarray | None:
        """The cached layout placed in ``box`` (``None`` if it does not fit inside)."""
        old, layout = self._box, self._layout
        if self._graph is None or old is None or layout is None:
            return None
        if old[0] < box[0] or old[1] < box[1] or old[2] > box[2] or old[3] > box[3]:
            return None
        placed = np.zeros((box[2] - box[0] + 1, box[3] - box[1] + 1), dtype=np.int8)
        i, j = old[0] - box[0], old[1] - box[1]
        placed[i : i + layout.shape[0], j : j + layout.shape[1]] = layout
        return placed

    def plan(
        self, beliefs: Beliefs, params: BDIParameters, goal: Cell, start: Cell | None = None
    ) -> Plan | None:
        """The cheapest route from ``start`` (the robot) to ``goal``, or ``None``."""
        start = beliefs.position if start is None else start
        if start == goal:
            return Plan((start,), 0.0)
        graph = self.graph(beliefs, params)
        if start not in graph or goal not in graph:
            return None
        try:
            cells = nx.astar_path(graph, start, goal, heuristic=chebyshev, weight="weight")
        except nx.NetworkXNoPath:
            return None
        cost = sum(graph[a][b]["weight"] for a, b in zip(cells[:-1], cells[1:], strict=True))
        return Plan(tuple(cells), float(cost))


def path_cost(cells: tuple[Cell, ...], beliefs: Beliefs, params: BDIParameters) -> float:
    """The planner's cost of following ``cells`` under the current beliefs."""
    enter = [1.0 + (0.0 if beliefs.known(c) else params.unknown_penalty) for c in cells]
    return float(sum((a + b) / 2.0 for a, b in zip(enter[:-1], enter[1:], strict=True)))


def _build(
    box: tuple[int, int, int, int], usable: np.ndarray, unknown: np.ndarray, penalty: float
) -> nx.Graph:
    """An 8-connected grid graph over the usable cells of ``box``.

    The weight of an edge is the mean cost of entering its two ends (1, plus
    ``penalty`` for a cell never seen), so a path's cost is its steps plus the penalty
    for each unknown cell it crosses (half for the last when it ends in one).
    """
    top, left = box[0], box[1]
    enter = 1.0 + penalty * unknown
    graph = nx.Graph()
    rows, cols = np.nonzero(usable)
    graph.add_nodes_from(zip((rows + top).tolist(), (cols + left).tolist(), strict=True))
    height, width = usable.shape
    for dr, dc in _STEPS:
        r0, r1 = 0, height - dr
        c0, c1 = max(0, -dc), width - max(0, dc)
        a = usable[r0:r1, c0:c1]
        b = usable[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        both = a & b
        ar, ac = np.nonzero(both)
        ar, ac = ar + r0, ac + c0
        br, bc = ar + dr, ac + dc
        weights = (enter[ar, ac] + enter[br, bc]) / 2.0
        graph.add_weighted_edges_from(
            zip(
                zip((ar + top).tolist(), (ac + left).tolist(), strict=True),
                zip((br + top).tolist(), (bc + left).tolist(), strict=True),
                weights.tolist(),
                strict=True,
            )
        )
    return graph


def _relink(
    graph: nx.Graph,
    box: tuple[int, int, int, int],
    layout: np.ndarray,
    changed: np.ndarray,
    penalty: float,
) -> None:
    """Re-make the nodes of ``changed`` cells (layout 0 unusable, 1 known, 2 unknown)."""
    top, left = box[0], box[1]
    height, width = layout.shape
    for i, j in changed.tolist():
        cell = (top + i, left + j)
        if cell in graph:
            graph.remove_node(cell)
        if not layout[i, j]:
            continue
        graph.add_node(cell)
        enter = 1.0 + penalty * (layout[i, j] == 2)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                ni, nj = i + dr, j + dc
                if (dr or dc) and 0 <= ni < height and 0 <= nj < width and layout[ni, nj]:
                    other = 1.0 + penalty * (layout[ni, nj] == 2)
                    graph.add_edge(cell, (top + ni, left + nj), weight=(enter + other) / 2.0)


PLANNER_KEY = "bdi_planner"
"""Where a mind keeps its :class:`Planner` in ``state.memory``."""


def mind_planner(state: MindState) -> Planner:
    """The mind's planner (one per episode, shared by its BDI agents)."""
    planner = state.memory.get(PLANNER_KEY)
    if planner is None:
        planner = state.memory[PLANNER_KEY] = Planner()
    return planner
