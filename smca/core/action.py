"""What a mind asks its body to do in one cycle.

The action is deliberately small: one of nine moves (stay or a step in one of eight
compass directions), optionally a transmit power level, and requests the body may
honour (a new perception radius, the energy spent on thinking). The world decides
what the action does.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np


class Move(IntEnum):
    """Stay, or one step to a compass neighbour. Index order matches ``Discrete(9)``."""

    STAY = 0
    N = 1
    NE = 2
    E = 3
    SE = 4
    S = 5
    SW = 6
    W = 7
    NW = 8

    @property
    def offset(self) -> tuple[int, int]:
        """(row, column) step of this move; north is row - 1."""
        return MOVE_OFFSETS[self]

    def rotated(self, eighths: int) -> Move:
        """This heading turned clockwise by ``eighths`` * 45 degrees (STAY stays)."""
        if self is Move.STAY:
            return self
        return Move((self - 1 + eighths) % 8 + 1)  # int arithmetic: .value is a slow property

    @classmethod
    def from_offset(cls, dr: int, dc: int) -> Move:
        """The move whose step has the signs of (dr, dc)."""
        return OFFSET_MOVES[(int(dr > 0) - int(dr < 0), int(dc > 0) - int(dc < 0))]


MOVE_OFFSETS: dict[Move, tuple[int, int]] = {
    Move.STAY: (0, 0),
    Move.N: (-1, 0),
    Move.NE: (-1, 1),
    Move.E: (0, 1),
    Move.SE: (1, 1),
    Move.S: (1, 0),
    Move.SW: (1, -1),
    Move.W: (0, -1),
    Move.NW: (-1, -1),
}
OFFSET_MOVES: dict[tuple[int, int], Move] = {v: k for k, v in MOVE_OFFSETS.items()}
MOVES: tuple[Move, ...] = tuple(Move)
"""Every move by its code: ``MOVES[code]`` is ``Move(code)``, faster."""
COMPASS: tuple[Move, ...] = MOVES[1:]


def as_move(value: object) -> Move | None:
    """``value`` as a :class:`Move` when it is one or a move code (an int in 0..8, numpy
    ints included, booleans not); ``None`` for anything else."""
    if type(value) is Move:
        return value  # type: ignore[return-value]
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        return None
    return MOVES[int(value)] if 0 <= value < len(MOVES) else None


@dataclass(frozen=True, slots=True)
class Action:
    """One cycle's request from a mind to its body.

    Attributes:
        move: where to step; the world refuses illegal steps (the robot stays).
        power_level: transmit power index for worlds with a radio; ``None`` elsewhere.
        perception_radius: a request to change the perception window from next cycle on.
        reposition: for worlds with a radio, a short repositioning step beside ``move``
            (the direction of a step on the link's scale, far shorter than a move), or
            ``None``; the world decides its length, bounds and cost.
        decision_cost: energy the mind spent deciding (the artificial-economics
            "cost of decision making"); a world may charge it.
    """

    move: Move = Move.STAY
    power_level: int | None = None
    perception_radius: int | None = None
    reposition: Move | None = None
    decision_cost: float = 0.0


STAY = Action()
