"""Affect: how hungry, ill and bored the robot feels, read from its percepts.

Hunger rises as energy falls (0 at the energy cap, 1 when empty); illness is 1 while
diseased; boredom counts the cycles since the robot last collected anything.
"""

from __future__ import annotations

from dataclasses import dataclass

from smca.core import MindState, Percept

AFFECT_KEY = "affect"


@dataclass(frozen=True, slots=True)
class Affect:
    hunger: float
    illness: float
    boredom: int

    def __str__(self) -> str:
        return f"hunger {self.hunger:.2f}, illness {self.illness:.0f}, boredom {self.boredom}"


def update_affect(percept: Percept, state: MindState) -> Affect:
    """This cycle's affect, kept in ``state.memory`` (boredom needs the last score)."""
    previous: Affect | None = state.memory.get(AFFECT_KEY)
    last_score = state.memory.get("affect_last_score", percept.score)
    collected = percept.score > last_score
    boredom = 0 if previous is None or collected else previous.boredom + 1
    affect = Affect(
        hunger=1.0 - percept.energy_fraction,
        illness=1.0 if percept.diseased else 0.0,
        boredom=boredom,
    )
    state.memory[AFFECT_KEY] = affect
    state.memory["affect_last_score"] = percept.score
    return affect


def current_affect(state: MindState) -> Affect | None:
    return state.memory.get(AFFECT_KEY)
