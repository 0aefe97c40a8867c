"""The reflexive layer: sense the border and the middle, move relative to the heading,
change path when blocked, never collide."""

from smca.reflexive.base import RELATIVE, ReflexiveAgent, open_moves, step_is_open
from smca.reflexive.guard import CollisionGuard
from smca.reflexive.movement import (
    MOVERS,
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
    relative_move,
)
from smca.reflexive.senses import SenseBoundary

__all__ = [
    "MOVERS",
    "RELATIVE",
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
    "open_moves",
    "reflexive_agents",
    "relative_move",
    "step_is_open",
]
