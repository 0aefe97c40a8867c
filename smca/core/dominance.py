"""The Additive Dominating Structure as a graph: agent -> agents it may dominate."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import networkx as nx

from smca.core.errors import MindError
from smca.core.layer import Layer
from smca.core.levels import level_rank

_CHECKED: dict[Hashable, dict[str, tuple[str, ...]]] = {}
"""The maps of the layouts checked so far (minds are usually built alike, by the
thousand)."""


def dominance_map(layers: Sequence[Layer]) -> dict[str, tuple[str, ...]]:
    """Agent name -> the agents it may dominate, checked as :func:`build_dominance_graph`
    checks them: edges only point to lower layers (so there is no cycle), and every agent
    is reachable from an agent of the top layer. An agent with ``dominates=None``
    dominates every agent of the next lower layer. Plain dictionaries: a mind is built
    in microseconds, and builds its networkx graph only when asked for it."""
    try:
        key: Hashable = tuple(
            (layer.level, tuple((a.name, _targets(a.dominates)) for a in layer)) for layer in layers
        )
        checked = _CHECKED.get(key)
    except TypeError:  # a name or target that cannot be hashed: checked below
        key, checked = None, None
    if checked is None:
        checked = _check(layers)
        if key is not None:
            if len(_CHECKED) >= 256:
                _CHECKED.clear()
            _CHECKED[key] = checked
    return dict(checked)


def _targets(dominates: Any) -> tuple[Any, ...] | None:
    return None if dominates is None else tuple(dominates)


def _check(layers: Sequence[Layer]) -> dict[str, tuple[str, ...]]:
    level_of: dict[str, str] = {}
    for layer in layers:
        for agent in layer:
            if agent.name in level_of:
                raise MindError(f"two agents are named {agent.name!r}")
            level_of[agent.name] = layer.level
    edges: dict[str, tuple[str, ...]] = {}
    for index, layer in enumerate(layers):
        for agent in layer:
            if agent.dominates is None:
                targets = [a.name for a in layers[index - 1]] if index > 0 else []
            else:
                targets = list(agent.dominates)
            for target in targets:
                if target not in level_of:
                    raise MindError(
                        f"agent {agent.name!r} dominates {target!r}, which is not in the mind"
                    )
            edges[agent.name] = tuple(dict.fromkeys(targets))
    rank_of = {name: level_rank(level) for name, level in level_of.items()}
    for source, targets in edges.items():
        for target in targets:
            if rank_of[target] >= rank_of[source]:
                raise MindError(
                    f"agent {source!r} ({level_of[source]}) may only dominate lower "
                    f"layers, not {target!r} ({level_of[target]})"
                )
    if not level_of:
        raise MindError("a mind needs at least one agent")
    top = max(rank_of.values())
    reached = {name for name, rank in rank_of.items() if rank == top}
    frontier = list(reached)
    while frontier:
        for target in edges[frontier.pop()]:
            if target not in reached:
                reached.add(target)
                frontier.append(target)
    missing = sorted(set(level_of) - reached)
    if missing:
        nodes = {
            agent.name: {"level": layer.level, "rank": index}
            for index, layer in enumerate(layers)
            for agent in layer
        }
        raise MindError(unreachable_message(nodes, missing))
    return edges


def build_dominance_graph(layers: Sequence[Layer]) -> nx.DiGraph:
    """Build and validate the dominance graph of a mind's layers (bottom up).

    Edges only point to lower layers, the graph has no cycles, and every agent is
    reachable from an agent of the top layer. An agent with ``dominates=None``
    dominates every agent of the next lower layer.
    """
    edges = dominance_map(layers)
    graph = nx.DiGraph()
    for index, layer in enumerate(layers):
        for agent in layer:
            graph.add_node(agent.name, level=layer.level, rank=index, cls=type(agent).__name__)
    graph.add_edges_from(
        (source, target) for source, targets in edges.items() for target in targets
    )
    return graph


def validate_dominance_graph(graph: nx.DiGraph) -> None:
    """Raise :class:`MindError` unless the graph is a proper dominating structure."""
    for source, target in graph.edges:
        if level_rank(graph.nodes[target]["level"]) >= level_rank(graph.nodes[source]["level"]):
            raise MindError(
                f"agent {source!r} ({graph.nodes[source]['level']}) may only dominate lower "
                f"layers, not {target!r} ({graph.nodes[target]['level']})"
            )
    if not nx.is_directed_acyclic_graph(graph):
        cycle = nx.find_cycle(graph)
        raise MindError(f"the dominance graph has a cycle: {cycle}")
    if graph.number_of_nodes() == 0:
        raise MindError("a mind needs at least one agent")
    top = max(level_rank(graph.nodes[n]["level"]) for n in graph)
    roots = [n for n in graph if level_rank(graph.nodes[n]["level"]) == top]
    reached = set(roots)
    for root in roots:
        reached |= nx.descendants(graph, root)
    missing = sorted(set(graph) - reached)
    if missing:
        raise MindError(unreachable_message(graph.nodes, missing))


def unreachable_message(nodes: Mapping[str, Mapping[str, Any]], missing: list[str]) -> str:
    """Which agents no one can hand control to, and how to fix it (``nodes``: name ->
    its ``level`` and ``rank``, as ``graph.nodes`` holds them)."""
    first = missing[0]
    rank = nodes[first]["rank"]
    above = sorted(n for n in nodes if nodes[n]["rank"] == rank + 1)
    named = ", ".join(f"{n} ({nodes[n]['level']})" for n in missing)
    shown = ", ".join(above[:4]) + (", ..." if len(above) > 4 else "")
    return (
        f"agents not reachable from the top layer: {named}. To give them control, add them "
        f'to the dominates of an agent of the layer above ({shown}): dominates = [..., "{first}"]; '
        f"or leave its dominates unset (it then dominates the whole layer below); or remove them"
    )


def to_text(graph: nx.DiGraph) -> str:
    """An indented listing of who dominates whom: top layer first, each layer's agents
    in priority order (the order its layer asks them in), their targets in the order
    given."""
    lines = []
    order = sorted(graph, key=lambda n: -graph.nodes[n]["rank"])  # stable: layer order
    current = None
    for node in order:
        level = graph.nodes[node]["level"]
        if level != current:
            lines.append(f"[{level}]")
            current = level
        targets = ", ".join(graph.successors(node)) or "-"
        lines.append(f"  {node} ({graph.nodes[node]['cls']}) -> {targets}")
    return "\n".join(lines)


def to_dot(graph: nx.DiGraph, name: str = "mind") -> str:
    """Graphviz DOT text, one cluster per layer, top layer first, agents in priority order."""
    lines = [f'digraph "{name}" {{', "  rankdir=TB;", "  node [shape=box, fontsize=10];"]
    levels = sorted({graph.nodes[n]["rank"] for n in graph}, reverse=True)
    for rank in levels:
        members = [n for n in graph if graph.nodes[n]["rank"] == rank]
        level = graph.nodes[members[0]]["level"]
        lines.append(f'  subgraph "cluster_{level}" {{')
        lines.append(f'    label="{level}";')
        lines += [f'    "{node}";' for node in members]
        lines.append("  }")
    lines += [f'  "{a}" -> "{b}";' for a, b in sorted(graph.edges)]
    lines.append("}")
    return "\n".join(lines)


def to_graphml(graph: nx.DiGraph) -> str:
    """GraphML text (node attributes: level, rank, class)."""
    return "\n".join(nx.generate_graphml(graph))
