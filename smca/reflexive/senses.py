"""Sensing the border and the middle of the environment."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from smca.core import BORDER, MindState, Move, Percept, Proposal, only_when_selected
from smca.reflexive.base import ReflexiveAgent


class SenseBoundary(ReflexiveAgent):
    """Notes whether the robot is at the border or in the middle; never acts itself.

    Writes ``scratch["at_border"]`` (the border is adjacent), ``scratch["in_middle"]``
    (no border in view) and ``scratch["toward_middle"]`` (the step that leads away from
    the border) for the other reflexive agents.
    """

    @only_when_selected
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None

    def perceive(self, percept: Percept, state: MindState) -> None:
        scratch = state.scratch
        if not percept.count(BORDER):  # the usual case
            scratch["at_border"], scratch["in_middle"], scratch["toward_middle"] = False, True, None
            return
        cells = percept.window == percept.code(BORDER)
        adjacent, away = _border_shape(cells.tobytes(), cells.shape, percept.radius)
        scratch["at_border"], scratch["in_middle"], scratch["toward_middle"] = adjacent, False, away


@lru_cache(maxsize=4096)
def _border_shape(cells: bytes, shape: tuple[int, ...], radius: int) -> tuple[bool, Move | None]:
    """Whether the border cells of a window (``cells``, its mask as bytes) are adjacent to
    the robot, and the step away from their mean offset (``None`` for none): the same few
    border shapes recur, so each is worked out once."""
    border = np.argwhere(np.frombuffer(cells, dtype=bool).reshape(shape)) - radius
    adjacent = bool((abs(border).max(axis=1) <= 1).any())
    mean = border.mean(axis=0)
    away = Move.from_offset(-round(float(mean[0])), -round(float(mean[1])))
    return adjacent, away if away is not Move.STAY else None
