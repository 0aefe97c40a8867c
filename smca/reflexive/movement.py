"""Moving forward, backward, left, right and diagonally relative to the heading."""

from __future__ import annotations

from typing import ClassVar

from smca.core import Agent, MindState, Move, Percept, Proposal, only_when_selected
from smca.core.tunable import Probability, Tunable
from smca.reflexive.base import RELATIVE, ReflexiveAgent, open_moves, step_is_open

TURNS = (-2, -1, 1, 2)
"""Wander's random turns in eighths of a circle, drawn uniformly."""


def relative_move(heading: Move, direction: str) -> Move:
    """The compass move for ``direction`` (a key of RELATIVE) given a heading."""
    return heading.rotated(RELATIVE[direction])


class MoveRelative(ReflexiveAgent):
    """Steps in one direction relative to the heading when a higher layer asks it to.

    If the adjoining cell is free it moves there; if it is blocked it changes path to
    the nearest open direction. On its own initiative it abstains.
    """

    direction: ClassVar[str] = "forward"

    @only_when_selected
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        if not state.delegated:
            return None
        move = relative_move(percept.heading, self.direction)
        if step_is_open(percept, state, move):
            return Proposal.act(move, f"{self.direction} is free")
        if not open_moves(percept, state):
            return Proposal.act(Move.STAY, f"{self.direction} blocked, nowhere to go")
        return Proposal.act(move, f"{self.direction} blocked: guard changes path")


def _mover(direction: str) -> type[MoveRelative]:
    name = "Move" + "".join(part.capitalize() for part in direction.split("_"))
    doc = f"Steps {direction.replace('_', ' ')} relative to the heading when asked."
    return type(name, (MoveRelative,), {"direction": direction, "__doc__": doc})


MoveForward = _mover("forward")
MoveBackward = _mover("backward")
MoveLeft = _mover("left")
MoveRight = _mover("right")
MoveForwardLeft = _mover("forward_left")
MoveForwardRight = _mover("forward_right")
MoveBackLeft = _mover("back_left")
MoveBackRight = _mover("back_right")

MOVERS: tuple[type[MoveRelative], ...] = (
    MoveForward,
    MoveForwardRight,
    MoveRight,
    MoveBackRight,
    MoveBackward,
    MoveBackLeft,
    MoveLeft,
    MoveForwardLeft,
)


class Wander(ReflexiveAgent):
    """Keeps its heading and changes path when blocked: the reflexive default behaviour.

    With probability ``turn_probability`` it turns 45 or 90 degrees at random; at the
    border it turns toward the middle (from :class:`SenseBoundary`).
    """

    tunable: ClassVar[tuple[str, ...]] = ("turn_probability",)
    turn_probability = Tunable(Probability)

    def __init__(self, name: str | None = None, *, turn_probability: float = 0.1, **kw) -> None:
        super().__init__(name, **kw)
        self.turn_probability = turn_probability

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        heading = percept.heading
        if state.scratch.get("at_border") and state.scratch.get("toward_middle") is not None:
            heading = state.scratch["toward_middle"]
            reason = "at the border: turn toward the middle"
        elif state.rng.random() < self.turn_probability:
            turn = TURNS[int(state.rng.integers(4))]  # what rng.choice(TURNS) draws
            heading = heading.rotated(turn)
            reason = f"random turn of {45 * turn} degrees"
        else:
            reason = "keep heading"
        if step_is_open(percept, state, heading):
            return Proposal.act(heading, reason)
        return Proposal.act(heading, reason + "; blocked, guard changes path")


def reflexive_agents() -> list[Agent]:
    """The standard reflexive society, in priority order (guard last)."""
    from smca.reflexive.guard import CollisionGuard
    from smca.reflexive.senses import SenseBoundary

    return [SenseBoundary(), *(m() for m in MOVERS), Wander(), CollisionGuard()]
