"""Movement resolution: the shortcut for uncontested boards agrees with the full rules."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fungus_world.classic import movement


def resolve_by_rounds(start, want, priority):
    """The rules applied literally, round after round, until nothing changes."""
    final = want.copy()
    while True:
        revert = np.zeros(start.size, dtype=bool)
        for i in range(start.size):
            if final[i] == start[i]:
                continue
            standing = np.flatnonzero(start == final[i])
            if standing.size and final[standing[0]] == start[i]:
                revert[i] = True  # a swap
                continue
            rivals = [j for j in range(start.size) if j != i and final[j] == final[i]]
            for j in rivals:
                if final[j] == start[j] or priority[j] > priority[i]:
                    revert[i] = True  # a robot stays there, or a better claimant
        if not revert.any():
            return final
        final[revert] = start[revert]


@st.composite
def boards(draw):
    cells = draw(st.integers(2, 30))
    m = draw(st.integers(1, cells))
    start = np.array(draw(st.permutations(range(cells)))[:m])
    want = np.array([draw(st.sampled_from([s, *range(cells)])) for s in start.tolist()])
    priority = np.array(draw(st.permutations(range(m))))
    return start, want, priority


@settings(max_examples=300, deadline=None)
@given(boards())
def test_resolve_follows_the_rules(board):
    start, want, priority = board
    expected = resolve_by_rounds(start, want, priority).tolist()
    assert movement.resolve(start, want, priority).tolist() == expected
    # A caller that knows whether anyone targets another robot's cell may say so.
    onto_robot = bool(np.isin(want[want != start], start).any())
    assert movement.resolve(start, want, priority, onto_robot).tolist() == expected


def test_contested_free_cell_goes_to_the_best_claimant_and_the_rest_stay():
    start = np.array([0, 2, 4])
    want = np.array([1, 1, 1])
    assert movement.resolve(start, want, np.array([0, 2, 1])).tolist() == [0, 1, 4]


def test_a_blocked_follower_stays_and_so_does_its_own_follower():
    start = np.array([0, 1, 2, 9])
    want = np.array([1, 2, 3, 3])  # 2 loses cell 3 to robot 3; 1 and 0 cannot follow
    assert movement.resolve(start, want, np.array([3, 2, 0, 1])).tolist() == [0, 1, 2, 3]
