"""Sensing the border and the middle of the environment."""

from __future__ import annotations

from smca.core import BORDER, MindState, Move, Percept, Proposal, only_when_selected
from smca.reflexive.base import ReflexiveAgent


class SenseBoundary(ReflexiveAgent):
    """Notes whether the robot is at the border or in the middle; never acts itself.

    Writes ``scratch["at_border"]`` (the border is adjacent), ``scratch["in_middle"]``
    (no border in view) and ``scratch["toward_middle"]`` (the step that leads away from
    the border) for the other reflexive agents.
    """

    batch_twin = "smca.reflexive.batch:SenseBoundaryKernel"

    @only_when_selected
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None

    def perceive(self, percept: Percept, state: MindState) -> None:
        border = percept.offsets_of(BORDER)
        if len(border) == 0:
            state.scratch.update(at_border=False, in_middle=True, toward_middle=None)
            return
        adjacent = bool((abs(border).max(axis=1) <= 1).any())
        mean = border.mean(axis=0)
        away = Move.from_offset(-round(float(mean[0])), -round(float(mean[1])))
        state.scratch.update(
            at_border=adjacent,
            in_middle=False,
            toward_middle=away if away is not Move.STAY else None,
        )
