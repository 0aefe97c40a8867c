"""What the learning layer asks of a learner, and how a config picks one.

A learner maps an observation (a numpy vector) to one of ``n_actions`` discrete actions
and improves from the transitions it is shown. :class:`TabularQLearner` and
:class:`MADQRLLearner` both satisfy :class:`Learner`;
:func:`~smca.learning.registry.make_learner` builds either (or a learner of one's own,
see :func:`~smca.learning.registry.register_learner`) from a config whose ``kind`` field
names it, so swapping one for the other is a change of config only. The registry reads
the protocol's methods and attributes from :class:`Learner` itself.

Run-time knobs, the same names on every learner, for a metacognition layer to tune:

- ``learner.learning_rate``: alpha of the table, or the optimiser's step size;
- ``learner.epsilon``: a fixed exploration rate, or None to follow the learner's schedule
  (``learner.current_epsilon`` is the value in effect).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from typing_extensions import Self


@runtime_checkable
class Learner(Protocol):
    """A discrete-action learner the learning layer can drive, save and measure."""

    n_actions: int
    """Number of discrete actions; actions are ``0..n_actions-1``."""
    steps: int
    """How many times :meth:`act` has been called (drives the exploration schedule)."""
    learning_rate: float
    """Step size of the updates; may be set at run time."""
    epsilon: float | None
    """Exploration override: a fixed epsilon, or None to follow the schedule."""

    def act(self, observation: np.ndarray) -> int:
        """An action for ``observation``, exploring per the schedule; advances ``steps``."""
        ...

    def greedy(self, observation: np.ndarray) -> int:
        """The best action for ``observation``, without exploration."""
        ...

    def observe(
        self,
        observation: np.ndarray,
        action: int,
        reward: float,
        next_observation: np.ndarray,
        done: bool = False,
    ) -> float | None:
        """Record a transition and run this step's update(s); the loss or TD error, or None
        if no update ran."""
        ...

    def begin_episode(self) -> None:
        """Forget per-episode history (e.g. MADQRL's state window); keep what was learned."""
        ...

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        """The Q-value of every action for ``observation``, shape ``(n_actions,)``."""
        ...

    def memory_bytes(self) -> int:
        """Total bytes of the learner's arrays, tensors and buffers."""
        ...

    def memory_breakdown(self) -> dict[str, int]:
        """Those bytes by part (table, parameters, optimiser state, replay, ...)."""
        ...

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write a checkpoint atomically, without pickle."""
        ...

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Self:
        """Read a checkpoint; raise ``CheckpointError`` for anything else."""
        ...


__all__ = ["Learner"]


def action_error(action: int, n_actions: int) -> ValueError:
    """The error of an observed ``action`` outside ``0..n_actions - 1``, one message for
    every learner (each tests the bound inline on its hot path and raises this)."""
    return ValueError(f"action {action} outside 0..{n_actions - 1}")
