"""The collision guard: the last word on every step, whichever layer chose it."""

from __future__ import annotations

from smca.core import Guard, MindState, Move, Percept
from smca.reflexive.base import open_moves, step_is_open, turn_distance


class CollisionGuard(Guard):
    """Turns an intended step into a legal one: never into a block, the border or a robot.

    A blocked step is replaced by the open step that turns least from it (ties broken
    by the mind's generator); with no open step the robot stays.
    """

    def legalise(self, percept: Percept, state: MindState, move: Move) -> tuple[Move, str]:
        if step_is_open(percept, state, move):
            return move, "step is free" if move is not Move.STAY else "stay"
        options = open_moves(percept, state)
        if not options:
            return Move.STAY, f"{move.name} blocked and no free neighbour: stay"
        best = min(turn_distance(move, m) for m in options)
        closest = [m for m in options if turn_distance(move, m) == best]
        chosen = closest[int(state.rng.integers(len(closest)))] if len(closest) > 1 else closest[0]
        return chosen, f"{move.name} blocked: changed path to {chosen.name}"


class StrictGuard(Guard):
    """Never into a block, the border or a robot, and never a step no layer chose: a
    blocked step is refused and the robot stays (a body that must not stray, such as a
    receiver held to its work plot)."""

    def legalise(self, percept: Percept, state: MindState, move: Move) -> tuple[Move, str]:
        if step_is_open(percept, state, move):
            return move, "step is free" if move is not Move.STAY else "stay"
        return Move.STAY, f"{move.name} blocked: refused, stay"
