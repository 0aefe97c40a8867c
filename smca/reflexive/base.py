"""The reflexive level: instinctive movement relative to the robot's heading."""

from __future__ import annotations

from typing import ClassVar

from smca.core import Agent, MindState, Move, Percept
from smca.core.action import MOVE_OFFSETS
from smca.core.percept import kind_names

RELATIVE: dict[str, int] = {
    "forward": 0,
    "forward_right": 1,
    "right": 2,
    "back_right": 3,
    "backward": 4,
    "back_left": 5,
    "left": 6,
    "forward_left": 7,
}
"""Relative direction -> clockwise turn from the heading, in eighths of a circle."""


class ReflexiveAgent(Agent):
    """Base of the reflexive layer's agents."""

    level: ClassVar[str] = "reflexive"


def step_is_open(percept: Percept, state: MindState, move: Move) -> bool:
    """Whether ``move`` leads to a free cell whose kind this cycle does not avoid
    (``Percept.is_free`` and ``Percept.kind_at`` in one: the guard and the movers ask
    this several times a cycle)."""
    if move is Move.STAY:
        return True
    dr, dc = MOVE_OFFSETS[move]
    radius = percept.radius
    r, c = radius + dr, radius + dc
    window = percept.window
    size = window.shape[0]
    if not (0 <= r < size and 0 <= c < size) or percept.blocked[r, c] or percept.robots[r, c]:
        return False
    avoid = state.avoid
    if avoid:
        code = int(window[r, c])
        name = kind_names(percept.legend).get(code)
        if name is None:
            raise KeyError(f"cell code {code} has no name in the legend")
        return name not in avoid
    return True


_COMPASS_MOVES = tuple(m for m in Move if m is not Move.STAY)


def open_moves(percept: Percept, state: MindState) -> list[Move]:
    """The compass moves that lead to a free, unavoided cell."""
    return [m for m in _COMPASS_MOVES if step_is_open(percept, state, m)]


def turn_distance(a: Move, b: Move) -> int:
    """How many eighths of a turn separate two headings (0..4)."""
    diff = abs(a - b) % 8  # IntEnum arithmetic, cheaper than .value
    return min(diff, 8 - diff)
