"""The learning level's agents: a :class:`Learner` wrapped as an SMCA agent.

A learning agent turns each percept into an observation, rewards the learner for what
its last choice led to, asks it for the next choice, and turns that choice into a
proposal (hand control to a lower agent, or a concrete action). Subclasses say what
the observation, the reward and the proposal are; the learning loop is here once.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from smca.core import Agent, MindState, Percept, Proposal
from smca.learning.protocol import Learner, make_learner


class LearningAgent(Agent):
    """Base of the learning layer's agents.

    Args:
        learner: a :class:`Learner`, or a learner config (mapping or model) to build one.

    ``learning_rate`` and ``epsilon`` are tunable and pass through to the learner, so a
    metacognition layer can change them with ``mind.adjust("<name>.epsilon", 0.1)``.
    """

    level: ClassVar[str] = "learning"
    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon")

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        name: str | None = None,
        **kw: Any,
    ) -> None:
        super().__init__(name, **kw)
        self.learner: Learner = learner if isinstance(learner, Learner) else make_learner(learner)
        self._last: tuple[np.ndarray, int, Percept] | None = None
        self.last_loss: float | None = None
        self.total_reward = 0.0

    # -- what a subclass defines ---------------------------------------------------------
    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        """The learner's view of this percept."""
        raise NotImplementedError

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        """What the last choice earned, judged from the percepts before and after it."""
        raise NotImplementedError

    def final_reward(self, before: Percept, state: MindState, died: bool) -> float:
        """The reward of the last choice of an episode (no next percept)."""
        return 0.0

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal:
        """The proposal that carries out learner action ``action``."""
        raise NotImplementedError

    # -- the learning loop ---------------------------------------------------------------
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        observation = np.asarray(self.observation(percept, state), dtype=np.float64)
        if self._last is not None:
            before_obs, before_action, before = self._last
            value = float(self.reward(before, percept, state))
            self.total_reward += value
            self.last_loss = self.learner.observe(before_obs, before_action, value, observation)
        action = int(self.learner.act(observation))
        self._last = (observation, action, percept)
        return self.proposal(action, percept, state)

    def on_end(self, state: MindState, died: bool) -> None:
        """Death ends the last choice's transition as terminal; a run cut off by time
        leaves it without an outcome, so it is dropped (a time limit is not a terminal
        state of the task, and teaching it as one would bias the values)."""
        if self._last is None:
            return
        if not died:
            self._last = None
            return
        before_obs, before_action, before = self._last
        value = float(self.final_reward(before, state, died))
        self.total_reward += value
        self.learner.observe(before_obs, before_action, value, before_obs, done=True)
        self._last = None

    def reset(self) -> None:
        """A new episode: the learner keeps what it learned but forgets its history."""
        self._last = None
        self.total_reward = 0.0
        self.learner.begin_episode()

    # -- run-time knobs ------------------------------------------------------------------
    @property
    def learning_rate(self) -> float:
        return self.learner.learning_rate

    @learning_rate.setter
    def learning_rate(self, value: float) -> None:
        self.learner.learning_rate = float(value)

    @property
    def epsilon(self) -> float | None:
        return self.learner.epsilon

    @epsilon.setter
    def epsilon(self, value: float | None) -> None:
        self.learner.epsilon = None if value is None else float(value)

    def memory_bytes(self) -> int:
        return self.learner.memory_bytes()
