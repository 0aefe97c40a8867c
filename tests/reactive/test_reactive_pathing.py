"""Breadth-first path maps inside the perception window."""

from __future__ import annotations

from collections import deque

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.core import COMPASS, MindState, Move
from smca.reactive.pathing import PathMap, path_map
from smca.testing import percept_from_rows

AVOID = frozenset({"bad_fungus"})


def reference_distances(rows, start, passable):
    """Plain BFS over the drawing, 8-connected, independent of smca."""
    size = len(rows)
    dist = np.full((size, size), -1, dtype=int)
    dist[start] = 0
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= nr < size and 0 <= nc < size):
                    continue
                if dist[nr, nc] < 0 and (rows[nr][nc] in passable or rows[nr][nc] == "@"):
                    dist[nr, nc] = dist[r, c] + 1
                    queue.append((nr, nc))
    return dist


def test_distances_on_a_drawn_window():
    rows = [
        ".....",
        ".###.",
        "..@..",
        ".....",
        ".....",
    ]
    pm = PathMap.build(percept_from_rows(rows), AVOID)
    expected = [
        [3, 3, 4, 3, 3],
        [2, -1, -1, -1, 2],
        [2, 1, 0, 1, 2],
        [2, 1, 1, 1, 2],
        [2, 2, 2, 2, 2],
    ]
    assert pm.distance.tolist() == expected


def test_robots_avoided_kinds_and_the_border_are_impassable_but_targets_are_not():
    rows = [
        "XXXXX",
        ".bR..",
        "ob@..",
        ".b...",
        "..#..",
    ]
    pm = PathMap.build(percept_from_rows(rows), AVOID)
    d = pm.distance
    assert d[0].tolist() == [-1] * 5  # border
    assert d[1, 2] == -1  # robot
    assert d[1, 1] == -1 and d[2, 1] == -1 and d[3, 1] == -1  # bad fungus
    assert d[4, 2] == -1  # block
    assert d[1, 3] == 1 and d[4, 1] == 2
    assert d[2, 0] == 4  # the ore behind the bad fungus: around via the bottom row
    assert d[1, 0] == 5  # only through the ore cell itself
    # with nothing avoided the ore is two steps away, through the bad fungus
    assert PathMap.build(percept_from_rows(rows), frozenset()).distance[2, 0] == 2


def test_first_moves_on_the_drawn_window():
    rows = [
        "..o..",
        "####.",
        "..@..",
        ".....",
        ".....",
    ]
    pm = PathMap.build(percept_from_rows(rows), AVOID)
    assert pm.distance[0, 2] == 4
    assert Move(int(pm.first[0, 2])) is Move.E
    assert pm.nearest(np.array([[0, 2]])) == (Move.E, 4)
    for move in COMPASS:
        dr, dc = move.offset
        if pm.distance[2 + dr, 2 + dc] == 1:
            assert Move(int(pm.first[2 + dr, 2 + dc])) is move


@st.composite
def windows(draw, sizes=(3, 5, 7)):
    size = draw(st.sampled_from(sizes))
    cells = draw(st.lists(st.sampled_from("...#XRbo"), min_size=size * size, max_size=size * size))
    rows = ["".join(cells[r * size : (r + 1) * size]) for r in range(size)]
    mid = size // 2
    rows[mid] = rows[mid][:mid] + "@" + rows[mid][mid + 1 :]
    return rows


@settings(max_examples=150, deadline=None)
@given(windows(), st.booleans())
def test_path_map_matches_a_reference_bfs(rows, avoid_bad):
    avoid = AVOID if avoid_bad else frozenset()
    passable = ".o" if avoid_bad else ".ob"
    pm = PathMap.build(percept_from_rows(rows), avoid)
    mid = len(rows) // 2
    expected = reference_distances(rows, (mid, mid), passable)
    assert pm.distance.tolist() == expected.tolist()
    # every reachable cell's first move starts a shortest path to it
    for r, c in np.argwhere(expected > 0):
        move = Move(int(pm.first[r, c]))
        assert move is not Move.STAY
        step = (mid + move.offset[0], mid + move.offset[1])
        assert expected[step] == 1
        from_step = reference_distances(rows, step, passable)
        assert from_step[r, c] == expected[r, c] - 1


def test_nearest_ignores_unreachable_cells_and_the_robots_own_cell():
    rows = [
        "o#o..",
        "##...",
        "..@..",
        "...#.",
        "....o",
    ]
    pm = PathMap.build(percept_from_rows(rows), AVOID)
    assert pm.nearest(np.empty((0, 2), dtype=int)) is None
    assert pm.nearest(np.array([[0, 0]])) is None  # walled in
    assert pm.nearest(np.array([[2, 2]])) is None  # where the robot stands
    move, steps = pm.nearest(np.array([[0, 0], [4, 4], [0, 2]]))
    assert steps == 2 and move in (Move.N, Move.NE)
    move, steps = pm.nearest(np.array([[0, 0], [4, 4]]))
    assert steps == 3 and move in (Move.E, Move.S)


def test_path_map_is_built_once_per_cycle_and_avoid_set():
    percept = percept_from_rows(["...", ".@.", "..."])
    state = MindState(0)
    first = path_map(percept, state, AVOID)
    assert path_map(percept, state, AVOID) is first
    other = path_map(percept, state, frozenset())
    assert other is not first
    state.begin_cycle(1)
    assert path_map(percept, state, AVOID) is not first
