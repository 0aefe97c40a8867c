"""The classic world's learning layer: learn which lower agent to hand control to.

The state is small and symbolic, after the Fungus World notes (section 5): the energy
band (low / mid / high), whether the robot is diseased, and a third feature that says
what the robot knows to go for. By default (``view="desire"``) that is the BDI layer's
own dominant desire (cure, eat, collect golden ore / crystal / ore, explore), the summary
of everything the beliefs hold, so the learner learns when to follow its BDI layer and
when to overrule it; ``view="sight"`` is the notes' "best resource in view" (none,
fungus, ore, crystal, golden ore, medicine), which the BDI layer sees too but which says
nothing of what it remembers. The actions are lower agents (by default the BDI agents);
a choice is held for ``hold`` world cycles and rewarded with what those cycles earned:
score gained + ``energy_weight`` * energy change, minus ``bad_fungus_penalty`` per bad
fungus eaten and ``death_penalty`` on death. All of these numbers are ours; the SMCA
papers give none.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, Literal

import numpy as np

from smca.core import MindState, Percept, Proposal
from smca.deliberative.deliberation import deliberate
from smca.deliberative.parameters import BDIParameters
from smca.deliberative.situation import (
    STANDARD_BDI_AGENTS,
    VISIBLE_CLASSES,
    agent_for_desire,
    best_in_view,
    energy_band,
)
from smca.learning.agent import LearningAgent
from smca.learning.protocol import Learner

DEFER = "defer"
"""The option of choosing nobody: the learning layer abstains and the layer below decides."""

BDI_OPTIONS: tuple[str, ...] = (*STANDARD_BDI_AGENTS, DEFER)
"""The standard deliberative agents, and deferring to their own choice: what the learner
chooses among by default."""

View = Literal["desire", "sight"]
VIEW_CLASSES: dict[str, int] = {"desire": len(STANDARD_BDI_AGENTS), "sight": len(VISIBLE_CLASSES)}
"""How many values the third feature of each view takes."""


def default_controller_learner(
    n_actions: int,
    seed: int = 0,
    kind: str = "qlearning",
    defer_index: int | None = None,
    classes: int = 6,
    gamma: float = 0.9,
    override_prior: float = -5.0,
) -> dict:
    """A learner config for the controller's 3 x 2 x ``classes`` state: tabular by default
    (alpha 0.2, gamma 0.9, epsilon 1.0 -> 0.05; the notes suggest 0.1, 0.9, 1.0 -> 0.05),
    or MADQRL on the same three numbers. With ``defer_index`` the table starts with a
    prior of 1 for deferring to the layer below and ``override_prior`` for every other
    option, so the learner trusts its BDI agents until it has learned better. The other
    options must start below what deferring will be learned to be worth: with 0, every
    option never tried looked better than deferring wherever things go badly (all real
    values negative), and a learner acting on what it learned handed control, when hungry,
    to agents it had never tried."""
    if kind == "qlearning":
        priors: float | list[float] = 0.0
        if defer_index is not None:
            priors = [1.0 if i == defer_index else override_prior for i in range(n_actions)]
        return {
            "kind": "qlearning",
            "n_actions": n_actions,
            "quantiser": {
                "low": [-0.5, -0.5, -0.5],
                "high": [2.5, 1.5, classes - 0.5],
                "bins": [3, 2, classes],
            },
            "alpha": 0.2,
            "gamma": gamma,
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
            "obs_scale": [2.0, 1.0, float(classes - 1)],
            "window": 5,
            "grid_side": 5,
            "epsilon": {"start": 1.0, "end": 0.05, "decay_steps": 300},
            "gamma": gamma,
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
        view: the third state feature, ``"desire"`` (the BDI layer's dominant desire) or
            ``"sight"`` (the best resource in view).
        gamma: the discount per choice of the default learner (a choice lasts ``hold``
            cycles, so the horizon is about ``hold / (1 - gamma)`` cycles).
        override_margin: how much more than deferring a greedy choice of another agent
            must be worth (in reward units) before it overrules the layer below.
        override_prior: the initial value of every option but deferring, for the default
            learner (see :func:`default_controller_learner`).
        hold: cycles a choice is kept before the learner chooses again; a higher layer
            taking control ends it early. Over 3 cycles one choice changes too little of a
            life for its value to stand out from the noise; 8 lets a choice reach a target.
        e_low, e_high: energy band edges.
    """

    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon", "hold")

    def __init__(
        self,
        name: str | None = "q_learner",
        *,
        options: Sequence[str] = BDI_OPTIONS,
        learner: Learner | Mapping[str, Any] | None = None,
        learner_kind: str = "qlearning",
        view: View = "desire",
        gamma: float = 0.9,
        override_margin: float = 0.0,
        override_prior: float = -5.0,
        seed: int = 0,
        hold: int = 8,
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
        if view not in VIEW_CLASSES:
            raise ValueError(f"view must be one of {', '.join(VIEW_CLASSES)}, got {view!r}")

        if learner is None:
            defer = options.index(DEFER) if DEFER in options else None
            learner = default_controller_learner(
                len(options),
                seed,
                learner_kind,
                defer,
                VIEW_CLASSES[view],
                gamma,
                override_prior,
            )
        dominates = kw.pop("dominates", [o for o in options if o != DEFER])
        super().__init__(learner, name, hold=hold, dominates=dominates, **kw)
        if self.learner.n_actions != len(options):
            raise ValueError(
                f"the learner has {self.learner.n_actions} actions but there are "
                f"{len(options)} options"
            )
        if override_margin < 0:
            raise ValueError(f"override_margin must be at least 0, got {override_margin}")
        self.options = options
        self.view = view
        self.override_margin = override_margin
        self.e_low, self.e_high = e_low, e_high
        self.energy_weight = energy_weight
        self.bad_fungus_penalty = bad_fungus_penalty
        self.death_penalty = death_penalty

    # -- the learner's view ------------------------------------------------------------
    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        band = energy_band(percept.energy, self.e_low, self.e_high)
        third = self.bdi_desire(percept, state) if self.view == "desire" else None
        if third is None:
            third = best_in_view(percept)
        return np.array([band, float(percept.diseased), third], dtype=np.float64)

    def bdi_desire(self, percept: Percept, state: MindState) -> int | None:
        """Index into the standard BDI agents of the one the BDI layer would put in charge
        this cycle (the last, explore, for a desire none of them has); ``None`` without a
        BDI layer among the options."""
        params = self._bdi_parameters(state)
        if params is None:
            return None
        desire = deliberate(percept, state, params).choice.desire
        agent = agent_for_desire(desire)
        if agent in STANDARD_BDI_AGENTS:
            return STANDARD_BDI_AGENTS.index(agent)
        return len(STANDARD_BDI_AGENTS) - 1

    def _bdi_parameters(self, state: MindState) -> BDIParameters | None:
        for option in self.options:
            params = getattr(state.agents.get(option), "params", None)
            if isinstance(params, BDIParameters):
                return params
        return None

    def choose(self, observation: np.ndarray, percept: Percept, state: MindState) -> int:
        """The learner's action, except that a greedy choice to overrule the layer below
        needs a value above deferring's by ``override_margin`` (else it defers)."""
        action = int(self.learner.act(observation))
        if self.override_margin <= 0 or DEFER not in self.options:
            return action
        defer = self.options.index(DEFER)
        if action == defer:
            return action
        q = np.asarray(self.learner.q_values(observation), dtype=np.float64)
        greedy = q[action] >= q.max()
        if greedy and q[action] < q[defer] + self.override_margin:
            return defer
        return action

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        value = (after.score - before.score) + self.energy_weight * (after.energy - before.energy)
        if after.diseased and not before.diseased:
            value -= self.bad_fungus_penalty
        return value

    def final_reward(self, before: Percept, state: MindState, died: bool) -> float:
        return -self.death_penalty if died else 0.0

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal | None:
        option = self.options[action]
        if option == DEFER:
            return None
        q = self.learner.q_values(self._last[0]) if self._last is not None else None
        value = f", Q={q[action]:.2f}" if q is not None else ""
        return Proposal.select(option, f"learned choice {option}{value} (held {self.hold})")

    def held_proposal(
        self, action: int, held: int, percept: Percept, state: MindState
    ) -> Proposal | None:
        option = self.options[action]
        if option == DEFER:
            return None
        return Proposal.select(option, f"holding {option} ({held}/{self.hold})")
