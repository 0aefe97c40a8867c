"""A reflexive-only mind: it always moves when it can and never collides."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.core import COMPASS, Move
from smca.minds import build_mind
from smca.testing import percept_from_rows


@st.composite
def windows(draw, sizes=(3, 5, 7)):
    size = draw(st.sampled_from(sizes))
    cells = draw(st.lists(st.sampled_from(".#XR"), min_size=size * size, max_size=size * size))
    rows = ["".join(cells[r * size : (r + 1) * size]) for r in range(size)]
    mid = size // 2
    rows[mid] = rows[mid][:mid] + "@" + rows[mid][mid + 1 :]
    return rows


def free_neighbours(rows):
    mid = len(rows) // 2
    return {m for m in COMPASS if rows[mid + m.offset[0]][mid + m.offset[1]] == "."}


@settings(max_examples=250, deadline=None)
@given(
    windows(),
    st.sampled_from(COMPASS),
    st.integers(0, 2**16),
    st.floats(0.0, 1.0),
)
def test_a_reflexive_mind_moves_when_it_can_and_never_collides(rows, heading, seed, turn):
    mind = build_mind("reflexive", seed=seed)
    mind.adjust("wander.turn_probability", turn)
    action = mind.decide(percept_from_rows(rows, heading=heading))
    free = free_neighbours(rows)
    if free:
        assert action.move in free
    else:
        assert action.move is Move.STAY
    assert mind.last_trace.by_level()["reflexive"].agent == "wander"


def _window(grid, robots, pos, radius):
    size = 2 * radius + 1
    rows = []
    for dr in range(-radius, radius + 1):
        row = []
        for dc in range(-radius, radius + 1):
            r, c = pos[0] + dr, pos[1] + dc
            if (dr, dc) == (0, 0):
                row.append("@")
            elif not (0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]):
                row.append("X")
            elif (r, c) in robots:
                row.append("R")
            else:
                row.append(grid[r, c])
        rows.append("".join(row))
    assert len(rows) == size
    return rows


def test_a_reflexive_mind_roams_a_cluttered_grid_without_a_collision():
    rng = np.random.default_rng(2024)
    grid = np.where(rng.random((14, 14)) < 0.2, "#", ".")
    robots = {(1, 12), (7, 7), (12, 2)}
    for cell in robots:
        grid[cell] = "."
    pos = (3, 3)
    grid[pos] = "."
    heading = Move.E
    mind = build_mind("reflexive", seed=7)
    visited = {pos}
    moved = 0
    for cycle in range(400):
        rows = _window(grid, robots, pos, radius=2)
        action = mind.decide(percept_from_rows(rows, heading=heading, cycle=cycle))
        if action.move is Move.STAY:
            assert not free_neighbours(rows)
            continue
        r, c = pos[0] + action.move.offset[0], pos[1] + action.move.offset[1]
        assert 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1], "stepped off the grid"
        assert grid[r, c] == ".", "stepped into a block"
        assert (r, c) not in robots, "stepped into a robot"
        pos, heading = (r, c), action.move
        visited.add(pos)
        moved += 1
    assert moved == 400
    assert len(visited) > 60
