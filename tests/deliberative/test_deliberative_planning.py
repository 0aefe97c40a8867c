"""A* over the believed map: around blocks, never through bad fungus, cheap to keep."""

from __future__ import annotations

import numpy as np
import pytest

from smca.deliberative import BDIParameters, Beliefs
from smca.deliberative.planning import Planner
from smca.testing import percept_from_rows

# the robot at (0, 0), a wall in column 1 from row -2 to 2, ore at (0, 2)
WALL = [
    ".......",
    "....#..",
    "....#..",
    "...@#o.",
    "....#..",
    "....#..",
    ".......",
]
BAD_WALL = [row.replace("#", "b") for row in WALL[:-1]] + ["....b.."]  # open only at the top


def believe(rows, **kw) -> Beliefs:
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(rows, **kw))
    return beliefs


def test_astar_goes_around_a_wall():
    beliefs = believe(WALL)
    plan = Planner().plan(beliefs, BDIParameters(unknown_passable=False), (0, 2))
    assert plan is not None
    assert plan.cells[0] == (0, 0) and plan.cells[-1] == (0, 2)
    assert plan.steps == 6  # up to row -3, over the end of the wall, down again
    assert any(cell[0] in (-3, 3) and cell[1] == 1 for cell in plan.cells)
    assert all(beliefs.passable(cell) for cell in plan.cells)
    for a, b in zip(plan.cells[:-1], plan.cells[1:], strict=True):
        assert max(abs(a[0] - b[0]), abs(a[1] - b[1])) == 1


def test_astar_never_steps_on_bad_fungus_even_when_it_is_the_only_way():
    beliefs = believe(BAD_WALL)
    params = BDIParameters(unknown_passable=False)
    plan = Planner().plan(beliefs, params, (0, 2))
    assert plan is not None and plan.steps == 6 and (-3, 1) in plan.cells  # the only gap
    assert all(beliefs.kind_at(cell) != "bad_fungus" for cell in plan.cells)
    closed = ["....b.."] + BAD_WALL[1:]
    assert Planner().plan(believe(closed), params, (0, 2)) is None


def test_unknown_cells_are_passable_at_a_penalty_or_not_at_all():
    beliefs = believe(WALL)
    goal = (0, 5)  # beyond the window: never seen
    assert Planner().plan(beliefs, BDIParameters(unknown_passable=False), goal) is None
    plan = Planner().plan(beliefs, BDIParameters(unknown_penalty=3.0), goal)
    assert plan is not None and plan.cells[-1] == goal
    unknown = [cell for cell in plan.cells if not beliefs.known(cell)]
    assert unknown and plan.cost == pytest.approx(plan.steps + 3.0 * (len(unknown) - 0.5))


def test_one_grid_per_revision_of_the_beliefs_serves_every_search():
    planner, params = Planner(), BDIParameters()
    beliefs = believe(WALL, cycle=0)
    grid = planner.grid(beliefs, params)
    assert planner.plan(beliefs, params, (0, 2)) is not None
    assert planner.plan(beliefs, params, (2, 2)) is not None
    assert planner.grid(beliefs, params) is grid and (planner.builds, planner.searches) == (1, 2)
    bad = [r[:5] + "b" + r[6:] if i == 2 else r for i, r in enumerate(WALL)]
    beliefs.revise(percept_from_rows(bad, cycle=1))  # bad fungus appears above the ore
    plan = planner.plan(beliefs, params, (0, 2))
    assert planner.builds == 2
    assert plan is not None and (-1, 2) not in plan.cells


def _cheapest_costs(beliefs: Beliefs, params: BDIParameters, box, start) -> dict:
    """Dijkstra over the same grid, written plainly: the reference for A*'s costs."""
    import heapq

    known_open, unknown = beliefs.open_and_unknown(*box, impassable=params.impassable)
    usable = known_open | unknown
    top, left = box[0], box[1]
    enter = 1.0 + params.unknown_penalty * unknown
    costs = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        cost, (r, c) = heapq.heappop(heap)
        if cost > costs[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                i, j = r + dr - top, c + dc - left
                if (dr or dc) and 0 <= i < usable.shape[0] and 0 <= j < usable.shape[1]:
                    if usable[i, j]:
                        step = (enter[r - top, c - left] + enter[i, j]) / 2.0
                        if cost + step < costs.get((r + dr, c + dc), float("inf")):
                            costs[(r + dr, c + dc)] = cost + step
                            heapq.heappush(heap, (cost + step, (r + dr, c + dc)))
    return costs


@pytest.mark.parametrize("seed", range(5))
def test_astar_finds_the_cheapest_path_and_equal_beliefs_give_equal_plans(seed):
    rng = np.random.default_rng(seed)
    chars = np.array(list("....#bof"))
    params, beliefs = BDIParameters(), Beliefs()
    position = np.array([0, 0])
    for cycle in range(25):
        rows = ["".join(rng.choice(chars, 7)) for _ in range(7)]
        rows[3] = rows[3][:3] + "@" + rows[3][4:]
        position += rng.integers(-3, 4, size=2)
        beliefs.revise(
            percept_from_rows(rows, position=tuple(int(v) for v in position), cycle=cycle)
        )
        planner = Planner()
        box = planner.box(beliefs, params)
        reference = _cheapest_costs(beliefs, params, box, beliefs.position)
        goals = [(int(rng.integers(box[0], box[2] + 1)), int(rng.integers(box[1], box[3] + 1)))]
        for goal in goals + list(reference)[:5]:
            plan = planner.plan(beliefs, params, goal)
            if goal not in reference:
                assert plan is None
                continue
            assert plan is not None and plan.cells[0] == beliefs.position
            assert plan.cells[-1] == goal
            assert plan.cost == pytest.approx(reference[goal])
            assert plan == Planner().plan(beliefs, params, goal)


@pytest.mark.parametrize("seed", range(3))
def test_the_grid_search_finds_the_path_networkx_astar_finds(seed):
    """The same route as ``networkx.astar_path`` on the believed grid as a weighted
    graph (neighbours in compass order, the Chebyshev heuristic), cell for cell."""
    import networkx as nx

    rng = np.random.default_rng(100 + seed)
    chars = np.array(list("....#bof"))
    params, beliefs = BDIParameters(), Beliefs()
    for cycle in range(6):
        rows = ["".join(rng.choice(chars, 7)) for _ in range(7)]
        rows[3] = rows[3][:3] + "@" + rows[3][4:]
        position = tuple(int(v) for v in rng.integers(-4, 5, size=2))
        beliefs.revise(percept_from_rows(rows, position=position, cycle=cycle))
    planner = Planner()
    grid = planner.grid(beliefs, params)
    compass = (-grid.width, 1 - grid.width, 1, grid.width + 1, grid.width, grid.width - 1, -1)
    graph = nx.DiGraph()
    for node, usable in enumerate(grid.usable):
        for step in (*compass, -grid.width - 1) if usable else ():
            if grid.usable[node + step]:
                weight = (grid.enter[node] + grid.enter[node + step]) / 2.0
                graph.add_edge(node, node + step, weight=weight)

    def chebyshev(a: int, b: int) -> int:
        (ra, ca), (rb, cb) = divmod(a, grid.width), divmod(b, grid.width)
        return max(abs(ra - rb), abs(ca - cb))

    source = grid.index(beliefs.position)
    top, left, bottom, right = planner.box(beliefs, params)
    found = 0
    for _ in range(40):
        goal = (int(rng.integers(top, bottom + 1)), int(rng.integers(left, right + 1)))
        target = grid.index(goal)
        plan = planner.plan(beliefs, params, goal)
        if target not in graph or source not in graph or not nx.has_path(graph, source, target):
            assert plan is None or plan.steps == 0
            continue
        path = nx.astar_path(graph, source, target, heuristic=chebyshev, weight="weight")
        assert plan is not None and plan.cells == tuple(grid.cell(i) for i in path)
        found += 1
    assert found > 10
