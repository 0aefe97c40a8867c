"""Minds written down as TOML or JSON: which agents in which layer, with their parameters.

    name = "gold_digger"
    base = "reactive"              # start from a standard mind (optional)

    [layers.reactive]
    prepend = [{ type = "SeekKind", name = "seek_gold_first", kinds = ["golden_ore"] }]
    remove = ["seek_ore"]

    [decision_costs]
    reactive = 0.05

Each agent entry is a type name (``"SeekOre"``) or a table with ``type``, an optional
``name`` and the constructor's keyword parameters. ``agents`` replaces a layer's
agents; ``prepend``, ``append`` and ``remove`` edit the base mind's layer.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import ConfigDict, Field, ValidationError

from smca.core import LEVELS, Agent, Layer, Mind, MindError
from smca.core.errors import printable
from smca.core.mind import CHARGE_BYPASSED_LAYERS
from smca.core.tunable import DecisionCost
from smca.files import InputFileError, read_document
from smca.finite import FiniteModel
from smca.registry import agent_class, build_agent

AgentEntry = str | dict[str, Any]


class LayerSpec(FiniteModel):
    """How one layer differs from the base mind's (or what it holds, with ``agents``)."""

    model_config = ConfigDict(extra="forbid")

    agents: list[AgentEntry] | None = None
    prepend: list[AgentEntry] = Field(default_factory=list)
    append: list[AgentEntry] = Field(default_factory=list)
    remove: list[str] = Field(default_factory=list)


class MindSpec(FiniteModel):
    """A mind in a config file."""

    model_config = ConfigDict(extra="forbid")

    name: str = "custom"
    base: str | None = None
    layers: dict[str, LayerSpec] = Field(default_factory=dict)
    decision_costs: dict[str, DecisionCost] = Field(default_factory=dict)
    """Energy each consulted layer costs, by level name: finite and not negative."""
    charge_bypassed_layers: bool = CHARGE_BYPASSED_LAYERS
    """A layer bypassed by a higher layer's selection pays its cost too (the default);
    false charges only the layers consulted."""

    def build(self, seed: Any = None, record_trace: bool = False) -> Mind:
        """The :class:`Mind` this spec describes."""
        return build_mind_from_spec(self, seed=seed, record_trace=record_trace)


def _split(entry: AgentEntry, level: str, index: int) -> tuple[str, dict[str, Any]]:
    if isinstance(entry, str):
        return entry, {}
    params = dict(entry)
    type_name = params.pop("type", None)
    if not isinstance(type_name, str):
        raise MindError(f"layers.{level} agent #{index + 1}: needs a 'type'")
    return type_name, params


def _entry(entry: AgentEntry, level: str, index: int) -> Agent:
    type_name, params = _split(entry, level, index)
    where = f"layers.{level} agent {params.get('name', type_name)!r}"
    agent = build_agent(type_name, params, where)
    if agent.level != level:
        raise MindError(f"{where}: a {agent.level} agent cannot sit in the {level} layer")
    return agent


def check_agent_types(spec: MindSpec) -> None:
    """Look up every agent type the spec names (importing ``module:Class`` modules from
    the working directory or installed packages only) before any agent is built."""
    for level, layer in spec.layers.items():
        for entries in (layer.agents or [], layer.prepend, layer.append):
            for index, entry in enumerate(entries):
                type_name, _ = _split(entry, level, index)
                agent_class(type_name)


def build_mind_from_spec(spec: MindSpec, seed: Any = None, record_trace: bool = False) -> Mind:
    from smca.minds import LADDER, standard_layer

    unknown = sorted(set(spec.layers) - set(LEVELS))
    if unknown:
        raise MindError(f"unknown layer {unknown[0]!r}; layers are {', '.join(LEVELS)}")
    check_agent_types(spec)
    agents: dict[str, list[Agent]] = {}
    if spec.base is not None:
        if spec.base not in LADDER:
            raise MindError(f"base: unknown mind {spec.base!r}; choose one of {', '.join(LADDER)}")
        for level in LADDER[: LADDER.index(spec.base) + 1]:
            agents[level] = list(standard_layer(level).agents)
    for level in LEVELS:
        layer = spec.layers.get(level)
        if layer is None:
            continue
        current = agents.get(level, [])
        if layer.agents is not None:
            current = [_entry(e, level, i) for i, e in enumerate(layer.agents)]
        missing = sorted(set(layer.remove) - {a.name for a in current})
        if missing:
            raise MindError(f"layers.{level}.remove: no agent named {missing[0]!r} to remove")
        current = [a for a in current if a.name not in layer.remove]
        current = (
            [_entry(e, level, i) for i, e in enumerate(layer.prepend)]
            + current
            + [_entry(e, level, i) for i, e in enumerate(layer.append)]
        )
        agents[level] = current
    layers = [Layer(level, agents[level]) for level in LEVELS if agents.get(level)]
    return Mind(
        layers,
        name=spec.name,
        seed=seed,
        decision_costs=spec.decision_costs or None,
        charge_bypassed_layers=spec.charge_bypassed_layers,
        record_trace=record_trace,
    )


def mind_spec_from_mapping(data: Mapping[str, Any], source: str = "mind config") -> MindSpec:
    try:
        return MindSpec.model_validate(dict(data))
    except ValidationError as error:
        first = error.errors()[0]
        where = printable(".".join(str(p) for p in first["loc"])) or "(top)"
        raise MindError(f"{source}: {where}: {printable(first['msg'])}") from None


def load_mind_spec(path: str | Path) -> MindSpec:
    """Read a mind config (TOML, or JSON by extension) within the limits of
    :mod:`smca.limits`; errors name the file."""
    try:
        data = read_document(path, "mind config")
    except InputFileError as error:
        raise MindError(str(error)) from None
    if not isinstance(data, dict):
        raise MindError(f"{path}: a mind config must be a table of fields")
    return mind_spec_from_mapping(data, str(path))


def load_mind(path: str | Path, seed: Any = None, record_trace: bool = False) -> Mind:
    """Build the mind a config file describes; errors name the file and the agent."""
    spec = load_mind_spec(path)
    try:
        return spec.build(seed=seed, record_trace=record_trace)
    except MindError as error:
        raise MindError(f"{path}: {error}") from None
