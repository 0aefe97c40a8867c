"""A* over the believed map: around blocks, never through bad fungus, cheap to keep."""

from __future__ import annotations

import numpy as np
import pytest

from smca.deliberative import BDIParameters, Beliefs, Planner
from smca.deliberative.planning import _build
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


def test_the_graph_is_kept_and_only_relinked_where_passability_changed():
    planner, params = Planner(), BDIParameters()
    beliefs = believe(WALL, cycle=0)
    graph = planner.graph(beliefs, params)
    assert (planner.builds, planner.updates) == (1, 0)
    beliefs.revise(percept_from_rows([r.replace("o", ".") for r in WALL], cycle=1))  # ore taken
    assert planner.graph(beliefs, params) is graph and planner.updates == 0
    bad = [r[:5] + "b" + r[6:] if i == 2 else r for i, r in enumerate(WALL)]
    beliefs.revise(percept_from_rows(bad, cycle=2))  # bad fungus appears above the ore
    assert planner.graph(beliefs, params) is graph and planner.updates == 1
    assert (-1, 2) not in graph
    plan = planner.plan(beliefs, params, (0, 2))
    assert plan is not None and (-1, 2) not in plan.cells
    assert planner.builds == 1


@pytest.mark.parametrize("seed", range(5))
def test_the_kept_graph_equals_one_built_from_scratch(seed):
    rng = np.random.default_rng(seed)
    chars = np.array(list("....#bof"))
    planner, params, beliefs = Planner(), BDIParameters(), Beliefs()
    position = np.array([0, 0])
    for cycle in range(25):
        rows = ["".join(rng.choice(chars, 7)) for _ in range(7)]
        rows[3] = rows[3][:3] + "@" + rows[3][4:]
        position += rng.integers(-3, 4, size=2)
        beliefs.revise(
            percept_from_rows(rows, position=tuple(int(v) for v in position), cycle=cycle)
        )
        kept = planner.graph(beliefs, params)
        box = planner.box(beliefs, params)
        known_open, unknown = beliefs.open_and_unknown(*box, impassable=params.impassable)
        fresh = _build(box, known_open | unknown, unknown, params.unknown_penalty)
        assert set(kept.nodes) == set(fresh.nodes)
        assert {frozenset(e) for e in kept.edges} == {frozenset(e) for e in fresh.edges}
        for a, b, data in fresh.edges(data=True):
            assert kept[a][b]["weight"] == pytest.approx(data["weight"])
    assert planner.builds == 1
