"""The ladder of cumulative minds: each is the one below plus its own layer (Additive)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

from smca.core import Layer, Mind
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents

LayerFactory = Callable[[], Layer]

LAYER_FACTORIES: dict[str, LayerFactory] = {
    "reflexive": lambda: Layer("reflexive", reflexive_agents()),
    "reactive": lambda: Layer("reactive", reactive_agents()),
}
"""The standard layer of each level, built fresh each time (agents hold state)."""

LADDER: tuple[str, ...] = tuple(LAYER_FACTORIES)
"""Mind names, bottom up; each mind holds every layer up to its own."""


def build_mind(
    name: str,
    *,
    seed: int | None = None,
    record_trace: bool = False,
    decision_costs: Mapping[str, float] | None = None,
) -> Mind:
    """The standard mind called ``name``: every standard layer up to that level."""
    if name not in LAYER_FACTORIES:
        raise KeyError(f"unknown mind {name!r}; choose one of {', '.join(LADDER)}")
    top = LADDER.index(name)
    layers = [LAYER_FACTORIES[level]() for level in LADDER[: top + 1]]
    return Mind(
        layers, name=name, seed=seed, record_trace=record_trace, decision_costs=decision_costs
    )
