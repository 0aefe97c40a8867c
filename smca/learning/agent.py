"""The learning level's agents: a :class:`Learner` wrapped as an SMCA agent.

A learning agent turns each percept into an observation, rewards the learner for what
its last choice led to, asks it for the next choice, and turns that choice into a
proposal (hand control to a lower agent, or a concrete action). Subclasses say what
the observation, the reward and the proposal are, and may say when the agent takes
part (:meth:`LearningAgent.active`) and how many cycles a choice is kept (``hold``);
the learning loop is here once.

A choice is learned from only over the cycles it was carried out. When a higher layer
takes control without asking the agent (metacontrol's norms, a K-line), the choice ends
at the cycle it lost control, and the learner learns that transition; the cycles that
followed under another agent's control are not credited to it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from smca.core import Agent, MindState, Percept, Proposal
from smca.core.tunable import Cycles, Tunable
from smca.learning.protocol import Learner
from smca.learning.registry import make_learner


class LearningAgent(Agent):
    """Base of the learning layer's agents.

    Args:
        learner: a :class:`Learner`, or a learner config (mapping or model) to build one.
        hold: cycles each choice is kept before the learner chooses again; the held
            cycles' rewards add up into the choice's one transition. A higher layer that
            takes control ends the choice early.

    ``learning_rate`` and ``epsilon`` are tunable and pass through to the learner, so a
    metacognition layer can change them with ``mind.adjust("<name>.epsilon", 0.1)``.
    """

    level: ClassVar[str] = "learning"
    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon")
    learns_across_episodes: ClassVar[bool] = True
    """What it learned outlives the episode (see :func:`smca.minds.learns`)."""
    hold = Tunable(Cycles)

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        name: str | None = None,
        *,
        hold: int = 1,
        **kw: Any,
    ) -> None:
        super().__init__(name, **kw)
        self.learner: Learner = learner if isinstance(learner, Learner) else make_learner(learner)
        self.hold = hold
        self._last: tuple[np.ndarray, int, Percept] | None = None
        """The choice being carried out: (observation, action, percept it was made on)."""
        self._judged: Percept | None = None
        """The latest percept the current choice's reward has been added up to."""
        self._earned = 0.0
        self._held = 0
        """The cycles the current choice has been carried out, this one included."""
        self._asked_at: int | None = None
        self._seen: tuple[Percept, np.ndarray] | None = None
        self._observed: tuple[Percept, np.ndarray] | None = None
        self.last_loss: float | None = None
        self.total_reward = 0.0
        self.interrupted = 0
        """Choices ended early because a higher layer took control (this episode)."""

    # -- what a subclass defines ---------------------------------------------------------
    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        """The learner's view of this percept."""
        raise NotImplementedError

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        """What the last choice earned between two percepts (one cycle, or more)."""
        raise NotImplementedError

    def final_reward(self, before: Percept, state: MindState, died: bool) -> float:
        """What the last choice of an episode earned beyond ``before`` (no next percept)."""
        return 0.0

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal | None:
        """The proposal that carries out learner action ``action``."""
        raise NotImplementedError

    def held_proposal(
        self, action: int, held: int, percept: Percept, state: MindState
    ) -> Proposal | None:
        """The proposal in the ``held``-th cycle of a kept choice (default: the same)."""
        return self.proposal(action, percept, state)

    def choose(self, observation: np.ndarray, percept: Percept, state: MindState) -> int:
        """The learner's action for ``observation`` (default: ``learner.act``, which
        explores as its schedule says)."""
        return int(self.learner.act(observation))

    def active(self, percept: Percept, state: MindState) -> bool:
        """Whether the agent makes a choice this cycle; when not, it abstains and starts
        no transition (default: always)."""
        return True

    # -- the learning loop ---------------------------------------------------------------
    def perceive(self, percept: Percept, state: MindState) -> None:
        """End a choice that a higher layer interrupted: if the agent was not asked in
        the previous cycle, its choice ran until the percept of that cycle."""
        seen = self._seen
        if self._last is not None and seen is not None and self._asked_at != seen[0].cycle:
            self._close(seen[0], state, seen[1])
            self.interrupted += 1
        self._seen = None
        if self._last is not None:  # what an interruption next cycle would end the choice on
            self._seen = (percept, self._observe(percept, state))

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        self._asked_at = percept.cycle
        observation: np.ndarray | None = None
        if self._last is not None:
            self._held += 1
            if self._held <= self.hold:
                self._earn(percept, state)
                return self.held_proposal(self._last[1], self._held, percept, state)
            observation = self._observe(percept, state)
            self._close(percept, state, observation)
        if not self.active(percept, state):
            return None
        if observation is None:
            observation = self._observe(percept, state)
        action = int(self.choose(observation, percept, state))
        self._last = (observation, action, percept)
        self._judged, self._earned, self._held = percept, 0.0, 1
        return self.proposal(action, percept, state)

    def _observe(self, percept: Percept, state: MindState) -> np.ndarray:
        """The observation of ``percept`` (made once per percept)."""
        if self._observed is None or self._observed[0] is not percept:
            observation = np.asarray(self.observation(percept, state), dtype=np.float64)
            self._observed = (percept, observation)
        return self._observed[1]

    def _earn(self, percept: Percept, state: MindState) -> None:
        assert self._judged is not None
        self._earned += float(self.reward(self._judged, percept, state))
        self._judged = percept

    def _close(
        self, percept: Percept, state: MindState, observation: np.ndarray | None = None
    ) -> None:
        """Learn the current choice's transition, ending at ``percept``."""
        assert self._last is not None
        if percept is not self._judged:
            self._earn(percept, state)
        before_obs, action, _ = self._last
        after = observation if observation is not None else self._observe(percept, state)
        self.total_reward += self._earned
        self.last_loss = self.learner.observe(before_obs, action, self._earned, after)
        self._last, self._judged, self._earned = None, None, 0.0

    def conclude(self, percept: Percept, state: MindState) -> None:
        """Learn the open choice's transition ending at ``percept`` without choosing again:
        for an episode cut off by time after its last outcome was seen (the last slot's
        reading came back), so that outcome is not lost. Call it before ``on_end``."""
        if self._last is None:
            return
        self._close(percept, state)

    def on_end(self, state: MindState, died: bool) -> None:
        """Death ends the last choice's transition as terminal; a run cut off by time
        leaves it without an outcome, so it is dropped (a time limit is not a terminal
        state of the task, and teaching it as one would bias the values)."""
        if self._last is None:
            return
        if not died:
            self._last = None
            return
        assert self._judged is not None
        before_obs, action, _ = self._last
        value = self._earned + float(self.final_reward(self._judged, state, died))
        self.total_reward += value
        self.learner.observe(before_obs, action, value, before_obs, done=True)
        self._last = None

    def reset(self) -> None:
        """A new episode: the learner keeps what it learned but forgets its history."""
        self._last, self._judged, self._earned = None, None, 0.0
        self._asked_at, self._seen, self._observed = None, None, None
        self.total_reward = 0.0
        self.interrupted = 0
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
