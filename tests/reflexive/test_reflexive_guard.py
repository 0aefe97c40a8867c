"""The collision guard: the last word on every step."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.core import COMPASS, MindState, Move
from smca.reflexive import CollisionGuard
from smca.reflexive.base import open_moves, step_is_open
from smca.testing import percept_from_rows


@st.composite
def windows(draw, alphabet=".#XR", sizes=(3, 5)):
    """A square window of random cells with the robot '@' in the middle."""
    size = draw(st.sampled_from(sizes))
    cells = draw(st.lists(st.sampled_from(alphabet), min_size=size * size, max_size=size * size))
    rows = ["".join(cells[r * size : (r + 1) * size]) for r in range(size)]
    mid = size // 2
    rows[mid] = rows[mid][:mid] + "@" + rows[mid][mid + 1 :]
    return rows


def char_at(rows, move):
    mid = len(rows) // 2
    dr, dc = move.offset
    return rows[mid + dr][mid + dc]


def free_in_drawing(rows, move, passable="."):
    return char_at(rows, move) in passable


def turns(a, b):
    diff = abs(COMPASS.index(a) - COMPASS.index(b))
    return min(diff, 8 - diff)


@settings(max_examples=300, deadline=None)
@given(windows(), st.sampled_from(list(Move)), st.integers(0, 2**16))
def test_the_guard_never_steps_into_a_block_border_or_robot(rows, intended, seed):
    percept = percept_from_rows(rows)
    move, why = CollisionGuard().legalise(percept, MindState(seed), intended)
    assert isinstance(move, Move) and isinstance(why, str)
    free = [m for m in COMPASS if free_in_drawing(rows, m)]
    if intended is Move.STAY:
        assert move is Move.STAY
    elif intended in free:
        assert move is intended
    elif free:
        assert move in free
        assert turns(intended, move) == min(turns(intended, m) for m in free)
    else:
        assert move is Move.STAY
    if move is not Move.STAY:
        assert free_in_drawing(rows, move)


@settings(max_examples=200, deadline=None)
@given(windows(alphabet=".#XRbo"), st.sampled_from(COMPASS), st.integers(0, 2**16))
def test_the_guard_treats_avoided_kinds_as_blocked(rows, intended, seed):
    percept = percept_from_rows(rows)
    state = MindState(seed)
    state.avoid = {"bad_fungus"}
    move, _ = CollisionGuard().legalise(percept, state, intended)
    free = [m for m in COMPASS if free_in_drawing(rows, m, passable=".o")]
    if free:
        assert move in free
    else:
        assert move is Move.STAY
    assert set(open_moves(percept, state)) == set(free)


def test_a_free_intended_move_is_kept():
    percept = percept_from_rows(["#.#", "#@#", "###"])
    move, why = CollisionGuard().legalise(percept, MindState(0), Move.N)
    assert move is Move.N
    assert why == "step is free"


def test_a_blocked_move_changes_to_the_closest_free_turn():
    # N blocked; NE (one eighth away) and S (four eighths away) free: NE wins.
    percept = percept_from_rows(["##.", "#@#", "#.#"])
    move, why = CollisionGuard().legalise(percept, MindState(0), Move.N)
    assert move is Move.NE
    assert "N blocked" in why and "NE" in why


def test_a_quarter_turn_beats_a_half_turn():
    # heading E blocked; only S (two eighths) and W (four eighths) free.
    percept = percept_from_rows(["###", ".@#", "#.#"])
    move, _ = CollisionGuard().legalise(percept, MindState(0), Move.E)
    assert move is Move.S


def test_ties_are_broken_by_the_minds_generator_and_stay_among_the_closest():
    percept = percept_from_rows([".#.", "#@#", "..."])
    chosen = {CollisionGuard().legalise(percept, MindState(seed), Move.N)[0] for seed in range(40)}
    assert chosen == {Move.NE, Move.NW}
    again = [CollisionGuard().legalise(percept, MindState(7), Move.N)[0] for _ in range(5)]
    assert len(set(again)) == 1  # the same seed gives the same choice


def test_boxed_in_the_robot_stays():
    for rows in (["###", "#@#", "###"], ["RRR", "X@#", "XXX"]):
        move, why = CollisionGuard().legalise(percept_from_rows(rows), MindState(0), Move.SE)
        assert move is Move.STAY
        assert "no free neighbour" in why


def test_an_intended_stay_stays():
    move, why = CollisionGuard().legalise(percept_from_rows(OPEN3), MindState(0), Move.STAY)
    assert move is Move.STAY and why == "stay"


OPEN3 = ["...", ".@.", "..."]


@pytest.mark.parametrize("char", ["#", "X", "R"])
def test_step_is_open_refuses_blocks_border_and_robots(char):
    rows = [f".{char}.", ".@.", "..."]
    percept = percept_from_rows(rows)
    state = MindState(0)
    assert not step_is_open(percept, state, Move.N)
    assert step_is_open(percept, state, Move.S)
    assert step_is_open(percept, state, Move.STAY)
    assert Move.N not in open_moves(percept, state)
    assert len(open_moves(percept, state)) == 7


def test_a_one_cell_window_allows_only_staying():
    percept = percept_from_rows(["@"])
    assert open_moves(percept, MindState(0)) == []
    assert CollisionGuard().legalise(percept, MindState(0), Move.N)[0] is Move.STAY


def test_the_guard_twin_tables_choose_what_the_guard_chooses_among():
    from smca.core import COMPASS
    from smca.reflexive.base import turn_distance
    from smca.reflexive.twins import _closest_steps

    count, choices = _closest_steps()
    for intent in Move:
        for open_set in range(256):
            options = [m for d, m in enumerate(COMPASS) if open_set >> d & 1]
            if intent is Move.STAY or not options:
                closest = options
            else:
                best = min(turn_distance(intent, m) for m in options)
                closest = [m for m in options if turn_distance(intent, m) == best]
            case = intent * 256 + open_set
            assert count[case] == len(closest)
            assert list(choices[case * 8 : case * 8 + len(closest)]) == [m.value for m in closest]
