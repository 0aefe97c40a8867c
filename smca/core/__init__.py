"""The small protocol every SMCA mind and world speaks: agents, layers, minds, percepts,
actions, the dominance graph and the decision trace."""

from smca.core.action import COMPASS, MOVES, STAY, Action, Move, as_move
from smca.core.agent import Agent, Guard, MindState, Proposal, only_when_selected
from smca.core.dominance import (
    build_dominance_graph,
    to_dot,
    to_graphml,
    to_text,
    validate_dominance_graph,
)
from smca.core.errors import AgentError, MindError, SmcaError
from smca.core.layer import Layer, ask
from smca.core.levels import LEVELS, level_rank
from smca.core.mind import DEFAULT_DECISION_COSTS, Mind
from smca.core.percept import BORDER, Percept, RadioReading
from smca.core.trace import CycleTrace, TraceEntry

__all__ = [
    "BORDER",
    "COMPASS",
    "DEFAULT_DECISION_COSTS",
    "LEVELS",
    "MOVES",
    "STAY",
    "Action",
    "Agent",
    "AgentError",
    "CycleTrace",
    "Guard",
    "Layer",
    "Mind",
    "MindError",
    "MindState",
    "Move",
    "Percept",
    "Proposal",
    "RadioReading",
    "SmcaError",
    "TraceEntry",
    "as_move",
    "ask",
    "build_dominance_graph",
    "level_rank",
    "only_when_selected",
    "to_dot",
    "to_graphml",
    "to_text",
    "validate_dominance_graph",
]
