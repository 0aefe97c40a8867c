"""Affect norms as metacontrol heuristics: each norm maps a feeling to a controller.

The norms are tried in order (illness, hunger, boredom); the first whose affect passes
its threshold picks the controlling agent. When none applies the default controller
(the learner, when the mind has one) is in charge. Thresholds are parameters a
metacognition layer may tune. Every default number is ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any, ClassVar

from pydantic import Strict

from smca.core import Agent, MindState, Percept, Proposal
from smca.core.tunable import Cycles, Probability, Tunable
from smca.metacontrol.affect import Affect, update_affect


class MetacontrolAgent(Agent):
    """Base of the metacontrol layer's agents."""

    level: ClassVar[str] = "metacontrol"


class AffectNorms(MetacontrolAgent):
    """Picks the controlling BDI agent or learner from hunger, illness and boredom.

    Args:
        hunger_threshold: hunger (1 - energy / cap) above which ``eat_controller`` rules.
        illness_threshold: illness above which ``cure_controller`` rules (1 = diseased).
        boredom_threshold: cycles without collecting after which ``bored_controller``
            rules (when not hungry).
        default_controller: in charge when no norm applies; ``None`` lets the layer
            below decide for itself.
    """

    tunable: ClassVar[tuple[str, ...]] = (
        "hunger_threshold",
        "illness_threshold",
        "boredom_threshold",
        "default_controller",
    )
    hunger_threshold = Tunable(Probability)
    illness_threshold = Tunable(Probability)
    boredom_threshold = Tunable(Cycles)
    default_controller = Tunable(Annotated[str, Strict()] | None)

    def __init__(
        self,
        name: str | None = None,
        *,
        hunger_threshold: float = 0.7,
        illness_threshold: float = 0.5,
        boredom_threshold: int = 60,
        cure_controller: str = "bdi_cure",
        eat_controller: str = "bdi_eat",
        bored_controller: str = "bdi_explore",
        default_controller: str | None = "q_learner",
        dominates: Sequence[str] | None = None,
        **kw: Any,
    ) -> None:
        controllers = [cure_controller, eat_controller, bored_controller]
        if default_controller is not None:
            controllers.append(default_controller)
        super().__init__(name, dominates=dominates if dominates is not None else controllers, **kw)
        self.hunger_threshold = hunger_threshold
        self.illness_threshold = illness_threshold
        self.boredom_threshold = boredom_threshold
        self.cure_controller = cure_controller
        self.eat_controller = eat_controller
        self.bored_controller = bored_controller
        self.default_controller = default_controller

    def __setattr__(self, name: str, value: Any) -> None:
        # a controller this agent may not hand control to would fail only when chosen,
        # cycles later: refuse it when it is set (by a checkpoint, mind.adjust)
        if name == "default_controller" and value is not None:
            allowed = getattr(self, "dominates", None)
            if allowed is not None and value not in allowed:
                raise ValueError(
                    f"default_controller: {value!r} is not among the agents "
                    f"{self.name} may hand control to ({', '.join(allowed)})"
                )
        super().__setattr__(name, value)

    def perceive(self, percept: Percept, state: MindState) -> None:
        update_affect(percept, state)

    def norm(self, affect: Affect) -> tuple[str | None, str]:
        """The controller the norms pick for ``affect``, and which norm fired."""
        if affect.illness > self.illness_threshold:
            return self.cure_controller, f"ill ({affect}): cure"
        if affect.hunger > self.hunger_threshold:
            return self.eat_controller, (
                f"hungry (hunger {affect.hunger:.2f} > {self.hunger_threshold:.2f}): eat"
            )
        if affect.boredom > self.boredom_threshold:
            return self.bored_controller, (
                f"bored ({affect.boredom} cycles without collecting > "
                f"{self.boredom_threshold}): explore"
            )
        return self.default_controller, f"content ({affect})"

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        affect = state.memory.get("affect") or update_affect(percept, state)
        controller, why = self.norm(affect)
        if controller is None:
            return None
        return Proposal.select(controller, why)


def metacontrol_agents(has_learner: bool = True) -> list[Agent]:
    """The standard metacontrol layer: one set of affect norms. Over the standard
    learning layer they also dominate its value learner, which never takes control but
    whose learning rate a layer above may tune."""
    if not has_learner:
        return [AffectNorms(default_controller=None)]
    norms = AffectNorms(default_controller="q_learner")
    norms.dominates = (*norms.dominates, "value_learner")
    return [norms]
