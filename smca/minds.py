"""The ladder of cumulative minds: each is the one below plus its own layer (Additive)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from smca.core import Agent, Layer, Mind
from smca.deliberative import deliberative_agents
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents


def learning_agents() -> list[Agent]:
    """The standard learning layer: a Q-learner that picks the controlling BDI agent."""
    from smca.learning import standard_agents

    return standard_agents()


def metacontrol_agents() -> list[Agent]:
    from smca.metacontrol import standard_agents

    return standard_agents()


def metacognition_agents() -> list[Agent]:
    from smca.metacognition import standard_agents

    return standard_agents()


AgentsFactory = Callable[[], list[Agent]]

STANDARD_AGENTS: dict[str, AgentsFactory] = {
    "reflexive": reflexive_agents,
    "reactive": reactive_agents,
    "deliberative": deliberative_agents,
    "learning": learning_agents,
    "metacontrol": metacontrol_agents,
    "metacognition": metacognition_agents,
}
"""The standard agents of each level, built fresh each time (agents hold state)."""

LADDER: tuple[str, ...] = tuple(STANDARD_AGENTS)
"""Mind names, bottom up; each mind holds every layer up to its own."""


def standard_layer(level: str) -> Layer:
    """A fresh standard layer of ``level``."""
    if level not in STANDARD_AGENTS:
        raise KeyError(f"no standard {level} layer; levels: {', '.join(LADDER)}")
    return Layer(level, STANDARD_AGENTS[level]())


def learns(mind: Mind) -> bool:
    """Whether ``mind`` keeps something from one episode to the next (a learner's values,
    K-lines): only then can lives lived before a measured one change it. An agent says so
    with a true ``learns_across_episodes`` class attribute."""
    return any(getattr(agent, "learns_across_episodes", False) for agent in mind.agents())


def build_mind(
    name: str,
    *,
    seed: object = None,
    record_trace: bool = False,
    decision_costs: Mapping[str, float] | None = None,
    charge_bypassed_layers: bool | None = None,
) -> Mind:
    """The standard mind called ``name``: every standard layer up to that level.
    ``charge_bypassed_layers`` None keeps :class:`Mind`'s default."""
    if name not in STANDARD_AGENTS:
        raise KeyError(f"unknown mind {name!r}; choose one of {', '.join(LADDER)}")
    top = LADDER.index(name)
    layers = [standard_layer(level) for level in LADDER[: top + 1]]
    extra = (
        {} if charge_bypassed_layers is None else {"charge_bypassed_layers": charge_bypassed_layers}
    )
    return Mind(
        layers,
        name=name,
        seed=seed,
        record_trace=record_trace,
        decision_costs=decision_costs,
        **extra,
    )
