"""The construction check of the dominance structure (plain dictionaries) against the
same rules checked on a networkx graph built straight from the declarations.

A mind checks its structure with :func:`dominance_map` and builds ``mind.graph`` only when
asked; these tests show that the two agree on every structure drawn: the same ones are
accepted (with the same edges), the same ones refused (with the same message), and what is
accepted is acyclic with every agent reachable from the top layer.
"""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.core import Agent, Layer, Mind, MindError, level_rank, validate_dominance_graph
from smca.core.dominance import dominance_map
from smca.core.levels import LEVELS
from smca.reflexive import CollisionGuard


class Member(Agent):
    """An abstaining agent of any level, for drawn structures."""

    def __init__(self, name: str, level: str, dominates: list[str] | None) -> None:
        super().__init__(name, dominates=dominates)
        self.level = level

    def propose(self, percept, state):
        return None


@st.composite
def structures(draw) -> list[Layer]:
    """Bottom-up layers (reflexive first, with the guard) whose agents declare any
    targets: lower layers, their own layer, higher layers, themselves, or the default."""
    upper = draw(st.lists(st.sampled_from(LEVELS[1:]), max_size=3, unique=True))
    levels = ["reflexive", *sorted(upper, key=level_rank)]
    sizes = [draw(st.integers(1 if i else 0, 3)) for i in range(len(levels))]
    names = [
        [f"{level}{j}" for j in range(size)] for level, size in zip(levels, sizes, strict=True)
    ]
    everyone = ["collision_guard", *(name for group in names for name in group)]
    layers = []
    for level, group in zip(levels, names, strict=True):
        agents: list[Agent] = [CollisionGuard()] if level == "reflexive" else []
        for name in group:
            default = draw(st.booleans())
            targets = None if default else draw(st.lists(st.sampled_from(everyone), max_size=4))
            agents.append(Member(name, level, targets))
        layers.append(Layer(level, agents))
    return layers


def networkx_check(layers: list[Layer]) -> nx.DiGraph:
    """The rules as the spec states them, on a networkx graph of the declared edges."""
    graph = nx.DiGraph()
    for index, layer in enumerate(layers):
        for agent in layer:
            graph.add_node(agent.name, level=layer.level, rank=index)
    for index, layer in enumerate(layers):
        for agent in layer:
            if agent.dominates is None:
                targets = [a.name for a in layers[index - 1]] if index else []
            else:
                targets = list(agent.dominates)
            graph.add_edges_from((agent.name, target) for target in targets)
    validate_dominance_graph(graph)
    return graph


def outcome(check, layers):
    try:
        result = check(layers)
    except MindError as error:
        return "refused", str(error)
    if isinstance(result, nx.DiGraph):
        return "accepted", sorted(result.edges)
    return "accepted", sorted((s, t) for s, targets in result.items() for t in targets)


@settings(max_examples=200, deadline=None)
@given(structures())
def test_the_dictionary_check_and_networkx_agree(layers):
    mine, theirs = outcome(dominance_map, layers), outcome(networkx_check, layers)
    assert mine == theirs
    if mine[0] == "accepted":
        mind = Mind(layers)
        graph = mind.graph
        assert sorted(graph.edges) == mine[1]
        assert nx.is_directed_acyclic_graph(graph)
        top = max(level_rank(graph.nodes[n]["level"]) for n in graph)
        roots = [n for n in graph if level_rank(graph.nodes[n]["level"]) == top]
        reached = set(roots).union(*(nx.descendants(graph, r) for r in roots))
        assert reached == set(graph)
        for source, target in graph.edges:
            assert mind.may_dominate(source, target)
    else:
        with pytest.raises(MindError):
            Mind(layers)


def test_drawn_structures_include_both_outcomes_and_every_refusal():
    """The strategy reaches accepted structures and each rule's refusal."""
    seen: set[str] = set()

    @settings(max_examples=150, deadline=None, database=None)
    @given(structures())
    def collect(layers):
        verdict, detail = outcome(dominance_map, layers)
        if verdict == "accepted":
            seen.add("accepted")
        elif "only dominate lower layers" in detail:
            seen.add("upward or sideways")
        elif "not reachable" in detail:
            seen.add("unreachable")

    collect()
    assert seen == {"accepted", "upward or sideways", "unreachable"}


def test_a_cycle_is_refused_by_both():
    """An upward edge closing a cycle: the dictionary check refuses it for the edge, as
    networkx's check does before it looks for cycles."""
    layers = [
        Layer("reflexive", [CollisionGuard(), Member("low", "reflexive", ["high"])]),
        Layer("reactive", [Member("high", "reactive", ["low", "collision_guard"])]),
    ]
    mine, theirs = outcome(dominance_map, layers), outcome(networkx_check, layers)
    assert mine == theirs
    assert mine[0] == "refused"


def test_a_layout_checked_before_is_checked_again_once_an_agent_changes_its_targets():
    def layers(targets):
        upper = Member("upper", "reactive", targets)
        return [Layer("reflexive", [CollisionGuard()]), Layer("reactive", [upper])]

    first = dominance_map(layers(["collision_guard"]))
    first["upper"] = ()  # a caller's edit reaches no later mind
    assert dominance_map(layers(["collision_guard"])) == {
        "collision_guard": (),
        "upper": ("collision_guard",),
    }
    with pytest.raises(MindError, match="not in the mind"):
        dominance_map(layers(["nobody"]))
    with pytest.raises(MindError, match="not reachable"):
        dominance_map(layers([]))
