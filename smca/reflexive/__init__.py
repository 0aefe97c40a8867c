"""The reflexive layer: sense the border and the middle, move relative to the heading,
change path when blocked, never collide.

Extension points: :class:`ReflexiveAgent` (a new sense or reflex), :class:`MoveRelative`
(a mover relative to the heading) and :class:`~smca.core.Guard` (the last word on a move);
:func:`standard_agents` is the standard layer. :class:`~smca.reflexive.guard.StrictGuard`
(refuse a blocked step rather than change path) is imported from its module.
"""

from smca.core import Agent
from smca.reflexive.base import ReflexiveAgent
from smca.reflexive.guard import CollisionGuard
from smca.reflexive.movement import (
    MoveBackLeft,
    MoveBackRight,
    MoveBackward,
    MoveForward,
    MoveForwardLeft,
    MoveForwardRight,
    MoveLeft,
    MoveRelative,
    MoveRight,
    Wander,
    reflexive_agents,
)
from smca.reflexive.senses import SenseBoundary


def standard_agents() -> list[Agent]:
    """A fresh standard reflexive layer, in priority order (the collision guard last)."""
    return reflexive_agents()


__all__ = [
    "CollisionGuard",
    "MoveBackLeft",
    "MoveBackRight",
    "MoveBackward",
    "MoveForward",
    "MoveForwardLeft",
    "MoveForwardRight",
    "MoveLeft",
    "MoveRelative",
    "MoveRight",
    "ReflexiveAgent",
    "SenseBoundary",
    "Wander",
    "reflexive_agents",
    "standard_agents",
]
