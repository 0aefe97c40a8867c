"""One stack for the learners of S seeds, whatever their kind.

:func:`stack_learners` takes the learners S seeds' minds were built with and returns
what steps them as one: a :class:`~smca.learning.stacked.StackedMADQRL` or
:class:`~smca.learning.stacked.StackedTabularQ` holding their whole state, or, for a
kind without a stacked twin (the uniform chooser of a no-learning arm, a learner of
one's own), :class:`LoopedLearners`, which calls each learner in turn through the same
seed-axis methods.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from smca.learning.protocol import Learner


class LoopedLearners:
    """S learners behind the stack methods (``act``, ``observe``, ``begin_episode`` with
    a seed axis and an ``active`` mask), each called in seed order: its own learner."""

    def __init__(self, learners: Sequence[Learner]) -> None:
        if not learners:
            raise ValueError("a stack needs at least one seed")
        self.learners = list(learners)
        self.n_seeds = len(self.learners)
        self.n_actions = self.learners[0].n_actions

    def _seeds(self, active) -> list[int]:
        if active is None:
            return list(range(self.n_seeds))
        return np.flatnonzero(np.asarray(active, dtype=bool)).tolist()

    def act(self, observations, active=None) -> np.ndarray:
        actions = np.full(self.n_seeds, -1, np.int64)
        for i in self._seeds(active):
            actions[i] = self.learners[i].act(observations[i])
        return actions

    def observe(
        self, observations, actions, rewards, next_observations, dones=None, active=None
    ) -> np.ndarray:
        out = np.full(self.n_seeds, np.nan)
        for i in self._seeds(active):
            done = False if dones is None else bool(dones[i])
            loss = self.learners[i].observe(
                observations[i], int(actions[i]), float(rewards[i]), next_observations[i], done
            )
            if loss is not None:
                out[i] = loss
        return out

    def begin_episode(self, active=None) -> None:
        for i in self._seeds(active):
            self.learners[i].begin_episode()

    def learner(self, seed_index: int) -> Learner:
        """Seed ``seed_index``'s learner itself (not a copy)."""
        return self.learners[seed_index]

    def memory_bytes(self, seed_index: int) -> int:
        return self.learners[seed_index].memory_bytes()


def stack_learners(learners: Sequence[Any], device: str = "cpu", **options: Any) -> Any:
    """The stack that steps ``learners`` (one per seed, one config but for the seed) as
    one, starting from their state; ``device`` and ``options`` (e.g. ``chunk``) reach a
    stacked MADQRL."""
    from smca.learning.madqrl import MADQRLLearner
    from smca.learning.tabular import TabularQLearner

    kinds = {type(learner) for learner in learners}
    if kinds == {MADQRLLearner}:
        from smca.learning.stacked.madqrl import StackedMADQRL

        return StackedMADQRL.from_learners(learners, device=device, **options)
    if kinds == {TabularQLearner}:
        from smca.learning.stacked.tabular import StackedTabularQ

        return StackedTabularQ.from_learners(learners)
    return LoopedLearners(learners)
