"""The learning layer's learners: a :class:`Learner` protocol, tabular Q-learning and
MADQRL (the paper's deep Q-learner), interchangeable by config via :func:`make_learner`."""

from smca.learning.agent import LearningAgent
from smca.learning.checkpoint import CheckpointError, atomic_write
from smca.learning.controller import ControllerLearner
from smca.learning.madqrl import MADQRLConfig, MADQRLLearner, q_network
from smca.learning.protocol import Learner, LearnerConfig, make_learner, parse_learner_config
from smca.learning.quantise import StateQuantiser
from smca.learning.replay import ReplayBatch, ReplayMemory
from smca.learning.schedule import EpsilonSchedule
from smca.learning.tabular import TabularQConfig, TabularQLearner

__all__ = [
    "CheckpointError",
    "ControllerLearner",
    "EpsilonSchedule",
    "Learner",
    "LearnerConfig",
    "LearningAgent",
    "MADQRLConfig",
    "MADQRLLearner",
    "ReplayBatch",
    "ReplayMemory",
    "StateQuantiser",
    "TabularQConfig",
    "TabularQLearner",
    "atomic_write",
    "make_learner",
    "parse_learner_config",
    "q_network",
]
