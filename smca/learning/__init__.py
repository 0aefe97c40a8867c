"""The learning layer's learners: a :class:`Learner` protocol, tabular Q-learning and
MADQRL (the paper's deep Q-learner), interchangeable by config via :func:`make_learner`,
and the learning agents that drive them.

Extension points: subclass :class:`LearningAgent` (observation, reward, proposal), and
make a learner of one's own known by kind with :func:`register_learner`. The torch-based
names (MADQRL, its replay memory) load on first use, so a mind with a tabular learner
never imports torch.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from smca.core import Agent
from smca.learning.agent import LearningAgent
from smca.learning.checkpoint import CheckpointError
from smca.learning.controller import ControllerLearner
from smca.learning.protocol import Learner
from smca.learning.quantise import StateQuantiser
from smca.learning.registry import make_learner, register_learner
from smca.learning.schedule import EpsilonSchedule
from smca.learning.tabular import TabularQConfig, TabularQLearner
from smca.learning.values import ValueLearner

if TYPE_CHECKING:
    from smca.learning.madqrl import MADQRLConfig, MADQRLLearner

_ON_FIRST_USE = {
    "MADQRLConfig": "smca.learning.madqrl",
    "MADQRLLearner": "smca.learning.madqrl",
}


def standard_agents() -> list[Agent]:
    """The standard learning layer: a Q-learner that picks the controlling BDI agent, and
    a value learner that teaches the BDI layer what each kind collected pays."""
    return [ControllerLearner(), ValueLearner()]


def __getattr__(name: str) -> Any:
    if name == "LearnerConfig":
        from typing import Annotated

        from pydantic import Field

        from smca.learning.madqrl import MADQRLConfig

        return Annotated[TabularQConfig | MADQRLConfig, Field(discriminator="kind")]
    module = _ON_FIRST_USE.get(name)
    if module is None:
        raise AttributeError(f"module 'smca.learning' has no attribute {name!r}")
    return getattr(import_module(module), name)


__all__ = [
    "CheckpointError",
    "ControllerLearner",
    "EpsilonSchedule",
    "Learner",
    "LearnerConfig",
    "LearningAgent",
    "MADQRLConfig",
    "MADQRLLearner",
    "StateQuantiser",
    "TabularQConfig",
    "TabularQLearner",
    "ValueLearner",
    "make_learner",
    "register_learner",
    "standard_agents",
]
