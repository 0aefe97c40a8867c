"""smca: the Society of Mind Cognitive Architecture.

Six layers of small agents (reflexive, reactive, deliberative, learning, metacontrol,
metacognition) composed into minds by the Additive Dominating Structure. The
architecture knows no world: it speaks through :class:`smca.core.Percept` and
:class:`smca.core.Action`.

The names a user needs first are here; they load on first use, so ``import smca`` is
instant and never imports torch::

    from smca import Agent, Layer, Mind, Move, Percept, Proposal, build_mind
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS = {
    "Action": "smca.core",
    "Agent": "smca.core",
    "AgentError": "smca.core",
    "Layer": "smca.core",
    "Mind": "smca.core",
    "MindError": "smca.core",
    "Move": "smca.core",
    "Percept": "smca.core",
    "Proposal": "smca.core",
    "build_mind": "smca.minds",
}

__all__ = [
    "Action",
    "Agent",
    "AgentError",
    "Layer",
    "Mind",
    "MindError",
    "Move",
    "Percept",
    "Proposal",
    "build_mind",
]

if TYPE_CHECKING:
    from smca.core import Action, Agent, AgentError, Layer, Mind, MindError, Move, Percept, Proposal
    from smca.minds import build_mind


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'smca' has no attribute {name!r}")
    return getattr(import_module(module), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
