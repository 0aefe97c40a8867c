"""The classic world's learning layer: learn which lower agent to hand control to.

The state is small and symbolic, after the Fungus World notes (section 5): the energy
band (low / mid / high), whether the robot is diseased, and the best resource in view
(none, fungus, ore, crystal, golden ore, medicine). The actions are lower agents (by
default the BDI agents); a choice is held for ``hold`` world cycles (counted by the
percepts' cycle numbers, so cycles in which a higher layer took control without asking
count too) and rewarded with what those cycles earned: score gained + ``energy_weight``
* energy change, minus ``bad_fungus_penalty`` per bad fungus eaten and ``death_penalty``
on death. All of these numbers are ours; the SMCA papers give none.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from smca.core import MindState, Percept, Proposal
from smca.core.tunable import Cycles, Tunable
from smca.learning.agent import LearningAgent
from smca.learning.protocol import Learner

DEFER = "defer"
"""The option of choosing nobody: the learning layer abstains and the layer below decides."""

BDI_OPTIONS: tuple[str, ...] = (
    "bdi_cure",
    "bdi_eat",
    "bdi_collect_golden_ore",
    "bdi_collect_crystal",
    "bdi_collect_ore",
    "bdi_explore",
    DEFER,
)
"""The standard deliberative agents, and deferring to their own choice: what the learner
chooses among by default."""

VISIBLE_CLASSES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("none", ()),
    ("fungus", ("standard_fungus", "small_fungus")),
    ("ore", ("ore",)),
    ("crystal", ("crystal",)),
    ("golden_ore", ("golden_ore",)),
    ("medicine", ("medicine",)),
)
"""Classes of "the best resource in view", worst first: the best is the last one seen."""


def default_controller_learner(
    n_actions: int, seed: int = 0, kind: str = "qlearning", defer_index: int | None = None
) -> dict:
    """A learner config for the controller's 3 x 2 x 6 state: tabular by default (alpha
    0.2, gamma 0.9, epsilon 1.0 -> 0.05; the notes suggest 0.1, 0.9, 1.0 -> 0.05), or
    MADQRL on the same three numbers. With ``defer_index`` the table starts with a prior
    of 1 for deferring to the layer below, so an untrained learner trusts its BDI agents
    until it has learned better."""
    if kind == "qlearning":
        priors: float | list[float] = 0.0
        if defer_index is not None:
            priors = [1.0 if i == defer_index else 0.0 for i in range(n_actions)]
        return {
            "kind": "qlearning",
            "n_actions": n_actions,
            "quantiser": {"low": [-0.5, -0.5, -0.5], "high": [2.5, 1.5, 5.5], "bins": [3, 2, 6]},
            "alpha": 0.2,
            "gamma": 0.9,
            "epsilon": {"start": 1.0, "end": 0.05, "decay_steps": 300},
            "initial_q": priors,
            "seed": seed,
        }
    if kind == "madqrl":
        return {
            "kind": "madqrl",
            "n_actions": n_actions,
            "observation_size": 3,
            "obs_offset": [0.0, 0.0, 0.0],
            "obs_scale": [2.0, 1.0, 5.0],
            "window": 5,
            "grid_side": 5,
            "epsilon": {"start": 1.0, "end": 0.05, "decay_steps": 300},
            "gamma": 0.9,
            "seed": seed,
        }
    raise ValueError(f"unknown learner kind {kind!r}; choose qlearning or madqrl")


class ControllerLearner(LearningAgent):
    """Learns which lower agent should control the robot in each situation (Q-learning by
    default; any :class:`Learner` by config).

    Args:
        options: the lower agents it may hand control to (default: the BDI agents), and
            ``"defer"``: let the layer below decide for itself.
        learner: a learner or learner config; default :func:`default_controller_learner`.
        hold: world cycles a choice is kept before the learner chooses again (counted
            from the percept's ``cycle``, whether or not this agent was asked in between).
        e_low, e_high: energy band edges.
    """

    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon", "hold")
    hold = Tunable(Cycles)

    def __init__(
        self,
        name: str | None = "q_learner",
        *,
        options: Sequence[str] = BDI_OPTIONS,
        learner: Learner | Mapping[str, Any] | None = None,
        learner_kind: str = "qlearning",
        seed: int = 0,
        hold: int = 3,
        e_low: float = 30.0,
        e_high: float = 60.0,
        energy_weight: float = 0.25,
        bad_fungus_penalty: float = 1.0,
        death_penalty: float = 20.0,
        **kw: Any,
    ) -> None:
        options = tuple(options)
        if not options:
            raise ValueError("a controller learner needs at least one option")
        if learner is None:
            defer = options.index(DEFER) if DEFER in options else None
            learner = default_controller_learner(len(options), seed, learner_kind, defer)
        dominates = kw.pop("dominates", [o for o in options if o != DEFER])
        super().__init__(learner, name, dominates=dominates, **kw)
        if self.learner.n_actions != len(options):
            raise ValueError(
                f"the learner has {self.learner.n_actions} actions but there are "
                f"{len(options)} options"
            )
        self.options = options
        self.hold = hold
        self.e_low, self.e_high = e_low, e_high
        self.energy_weight = energy_weight
        self.bad_fungus_penalty = bad_fungus_penalty
        self.death_penalty = death_penalty
        self._chosen_at = 0
        self._choice = 0
        self._earned = 0.0
        self._previous: Percept | None = None

    # -- the learner's view ------------------------------------------------------------
    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        band = 0 if percept.energy < self.e_low else 1 if percept.energy < self.e_high else 2
        best = 0
        for index, (_, kinds) in enumerate(VISIBLE_CLASSES):
            if any(percept.sees(kind) for kind in kinds):
                best = index
        return np.array([band, float(percept.diseased), best], dtype=np.float64)

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        value = (after.score - before.score) + self.energy_weight * (after.energy - before.energy)
        if after.diseased and not before.diseased:
            value -= self.bad_fungus_penalty
        return value

    def final_reward(self, before: Percept, state: MindState, died: bool) -> float:
        return self._earned - (self.death_penalty if died else 0.0)

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal | None:
        option = self.options[action]
        if option == DEFER:
            return None
        q = self.learner.q_values(self._last[0]) if self._last is not None else None
        value = f", Q={q[action]:.2f}" if q is not None else ""
        return Proposal.select(option, f"learned choice {option}{value} (held {self.hold})")

    # -- holding a choice for several cycles -------------------------------------------
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        held = percept.cycle - self._chosen_at + 1  # the cycle this would be of the choice
        if self._last is not None and 1 < held <= self.hold:
            before = self._previous or self._last[2]
            self._earned += float(self.reward(before, percept, state))
            self._previous = percept
            option = self.options[self._choice]
            if option == DEFER:
                return None
            return Proposal.select(option, f"holding {option} ({held}/{self.hold})")
        observation = np.asarray(self.observation(percept, state), dtype=np.float64)
        if self._last is not None:
            before_obs, before_action, before = self._last
            last = self._previous or before
            value = self._earned + float(self.reward(last, percept, state))
            self.total_reward += value
            self.last_loss = self.learner.observe(before_obs, before_action, value, observation)
        self._choice = int(self.learner.act(observation))
        self._last = (observation, self._choice, percept)
        self._previous = None
        self._chosen_at = percept.cycle
        self._earned = 0.0
        return self.proposal(self._choice, percept, state)

    def reset(self) -> None:
        super().reset()
        self._chosen_at, self._choice, self._earned, self._previous = 0, 0, 0.0, None
