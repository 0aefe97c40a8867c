"""Learn what each collected kind is worth from what the robot is paid for it.

The BDI layer chooses what to collect by the utility of each option, and the utility
rests on the score values it was given (:class:`BDIParameters.score_values`). Where the
world pays otherwise, the BDI layer goes on chasing what it was told is worth most, and
the controller learner cannot help: its state (energy band, health, the BDI layer's
desire) says nothing of what an item paid. A :class:`ValueLearner` watches each
collection (the kind the robot stepped onto and the score it gained) and moves the BDI
layer's value of that kind towards the payment, by a recency-weighted average (so a
world whose values change is followed too). The values it learned outlive the episode.

This agent is ours: the SMCA papers name a Q-learner at this level and no value learner.
"""

from __future__ import annotations

from typing import Any, ClassVar

from smca.core import Agent, MindState, Percept, Proposal
from smca.core.tunable import Probability, Tunable
from smca.deliberative.parameters import BDIParameters


class ValueLearner(Agent):
    """Learns the score each collected kind pays and gives it to the BDI layer.

    Args:
        learning_rate: how far each payment moves the value towards itself (1: the
            value is the last payment; the given value is the starting estimate).

    It never proposes: it only perceives, and changes the BDI layer's score values
    (shared by all BDI agents of the mind) after a collection that paid other than
    expected.
    """

    level: ClassVar[str] = "learning"
    tunable: ClassVar[tuple[str, ...]] = ("learning_rate",)
    learns_across_episodes: ClassVar[bool] = True
    learning_rate = Tunable(Probability)

    def __init__(
        self, name: str | None = "value_learner", *, learning_rate: float = 0.5, **kw: Any
    ):
        super().__init__(name, **kw)
        self.learning_rate = learning_rate
        self.values: dict[str, float] = {}
        """What each kind collected so far paid, as learned (kind -> score)."""
        self.collections = 0
        """Collections learned from, over every episode."""
        self._previous: Percept | None = None

    def perceive(self, percept: Percept, state: MindState) -> None:
        previous, self._previous = self._previous, percept
        params = bdi_parameters(state)
        if params is None:
            return
        if self.values and any(params.score_values.get(k) != v for k, v in self.values.items()):
            params.score_values = {**params.score_values, **self.values}  # a fresh BDI society
        if previous is None or percept.score == previous.score:
            return
        kind = collected_kind(previous, percept)
        if kind is None or kind not in params.score_values:
            return
        paid = percept.score - previous.score
        value = params.score_values[kind]
        value += self.learning_rate * (paid - value)
        self.values[kind] = value
        self.collections += 1
        params.score_values = {**params.score_values, kind: value}

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None

    def reset(self) -> None:
        """A new episode: the values learned are kept."""
        self._previous = None


def collected_kind(before: Percept, after: Percept) -> str | None:
    """The kind the robot stepped onto between two consecutive percepts (``None`` when
    it did not move, or the cell lay outside the earlier window)."""
    dr = after.position[0] - before.position[0]
    dc = after.position[1] - before.position[1]
    if (dr, dc) == (0, 0) or max(abs(dr), abs(dc)) > before.radius:
        return None
    return before.kind_at(dr, dc)


def bdi_parameters(state: MindState) -> BDIParameters | None:
    """The BDI layer's shared parameters, from the first agent of the mind that has them."""
    for agent in state.agents.values():
        params = getattr(agent, "params", None)
        if isinstance(params, BDIParameters):
            return params
    return None
