"""Layers and the dominance graph of the Additive Dominating Structure."""

from __future__ import annotations

import networkx as nx
import pytest

from smca.core import (
    Agent,
    Layer,
    Mind,
    MindError,
    MindState,
    Proposal,
    build_dominance_graph,
    level_rank,
    to_text,
    validate_dominance_graph,
)
from smca.minds import LADDER, build_mind
from smca.reactive import SeekCrystal, SeekMedicine, SeekOre, reactive_agents
from smca.reflexive import CollisionGuard, MoveForward, SenseBoundary, Wander, reflexive_agents
from smca.testing import percept_from_rows


class Planner(Agent):
    """A deliberative stand-in that always abstains."""

    level = "deliberative"

    def propose(self, percept, state):
        return None


class Levelless(Agent):
    """An agent whose class forgot to set a level."""

    def propose(self, percept, state):
        return None


class Fixed(Agent):
    """A reactive agent that always answers the same proposal."""

    level = "reactive"

    def __init__(self, name, proposal, **kw):
        super().__init__(name, **kw)
        self.proposal = proposal

    def propose(self, percept, state):
        return self.proposal


def reflexive_layer():
    return Layer("reflexive", [Wander(), CollisionGuard()])


# -- layers ----------------------------------------------------------------------------


def test_layer_rejects_an_unknown_level():
    with pytest.raises(MindError, match="unknown level"):
        Layer("instinct", [])


@pytest.mark.parametrize(
    ("level", "agent"),
    [("reflexive", SeekOre()), ("reactive", Wander()), ("reactive", Planner())],
)
def test_layer_rejects_agents_of_another_level(level, agent):
    with pytest.raises(MindError, match=agent.name):
        Layer(level, [agent])


def test_layer_rejects_a_level_less_agent():
    with pytest.raises(MindError, match="level-less"):
        Layer("reactive", [Levelless()])


def test_layer_rejects_something_that_is_not_an_agent():
    with pytest.raises(MindError, match="not an smca Agent"):
        Layer("reflexive", [Wander(), object()])


def test_layer_rejects_duplicate_names():
    with pytest.raises(MindError, match="two agents named 'wander'"):
        Layer("reflexive", [Wander(), Wander()])
    with pytest.raises(MindError, match="'ore'"):
        Layer("reactive", [SeekOre("ore"), SeekCrystal("ore")])


def test_same_class_twice_under_different_names_is_fine():
    layer = Layer("reactive", [SeekOre("ore_a"), SeekOre("ore_b")])
    assert [a.name for a in layer] == ["ore_a", "ore_b"]


def test_layer_lookup_order_and_membership():
    agents = reflexive_agents()
    layer = Layer("reflexive", agents)
    assert len(layer) == len(agents)
    assert list(layer) == agents
    assert "wander" in layer and "collision_guard" in layer
    assert "seek_ore" not in layer
    assert layer["wander"] is agents[-2]
    with pytest.raises(KeyError):
        layer["seek_ore"]


def test_default_names_are_snake_cased_class_names():
    assert SeekMedicine().name == "seek_medicine"
    assert CollisionGuard().name == "collision_guard"
    assert SenseBoundary().name == "sense_boundary"
    assert MoveForward().name == "move_forward"


def test_arbitrate_picks_the_first_agent_that_does_not_abstain():
    percept = percept_from_rows(["...", ".@.", "..."])
    first = Fixed("first", None)
    second = Fixed("second", Proposal(reason="second"))
    third = Fixed("third", Proposal(reason="third"))
    layer = Layer("reactive", [first, second, third])
    agent, proposal = layer.arbitrate(list(layer), percept, MindState(0))
    assert agent is second and proposal.reason == "second"
    assert layer.arbitrate([first], percept, MindState(0)) is None


# -- the dominance graph -----------------------------------------------------------------


@pytest.mark.parametrize("name", LADDER)
def test_standard_minds_have_a_valid_dominance_graph(name):
    mind = build_mind(name)
    graph = mind.graph
    assert set(graph) == {a.name for a in mind.agents()}
    assert nx.is_directed_acyclic_graph(graph)
    for source, target in graph.edges:
        assert level_rank(graph.nodes[target]["level"]) < level_rank(graph.nodes[source]["level"])
    validate_dominance_graph(graph)  # does not raise


def test_reactive_agents_dominate_every_reflexive_agent_by_default():
    graph = build_mind("reactive").graph
    reflexive = {a.name for a in reflexive_agents()}
    for agent in reactive_agents():
        assert set(graph.successors(agent.name)) == reflexive
    for name in reflexive:
        assert graph.out_degree(name) == 0


def test_dominance_graph_exports_to_graphml_and_text(tmp_path):
    graph = build_mind("reactive").graph
    path = tmp_path / "ads.graphml"
    nx.write_graphml(graph, path)
    back = nx.read_graphml(path)
    assert set(back) == set(graph)
    assert set(back.edges) == set(graph.edges)
    text = to_text(graph)
    lines = text.splitlines()
    assert lines[0] == "[reactive]"
    assert "[reflexive]" in lines
    assert lines.index("[reactive]") < lines.index("[reflexive]")
    assert any(line.strip().startswith("seek_ore (SeekOre) -> ") for line in lines)
    assert "  wander (Wander) -> -" in lines


def test_an_edge_to_the_same_layer_is_refused():
    layers = [
        reflexive_layer(),
        Layer("reactive", [SeekOre(), SeekCrystal(dominates=["seek_ore"])]),
    ]
    with pytest.raises(MindError, match="may only dominate lower layers"):
        build_dominance_graph(layers)


def test_an_edge_to_a_higher_layer_is_refused():
    layers = [
        Layer("reflexive", [Wander(dominates=["seek_ore"]), CollisionGuard()]),
        Layer("reactive", [SeekOre()]),
    ]
    with pytest.raises(MindError, match="'wander'"):
        build_dominance_graph(layers)


def test_an_agent_dominating_itself_is_refused():
    layers = [reflexive_layer(), Layer("reactive", [SeekOre(dominates=["seek_ore", "wander"])])]
    with pytest.raises(MindError, match="may only dominate lower layers"):
        build_dominance_graph(layers)


def test_a_hand_built_cyclic_graph_is_refused():
    graph = nx.DiGraph()
    graph.add_node("a", level="reactive", rank=1, cls="A")
    graph.add_node("b", level="reflexive", rank=0, cls="B")
    graph.add_edges_from([("a", "b"), ("b", "a")])
    with pytest.raises(MindError):
        validate_dominance_graph(graph)


def test_an_empty_graph_is_refused():
    with pytest.raises(MindError):
        validate_dominance_graph(nx.DiGraph())


def test_dominating_a_missing_agent_is_refused():
    layers = [reflexive_layer(), Layer("reactive", [SeekOre(dominates=["wander", "ghost"])])]
    with pytest.raises(MindError, match="'ghost'"):
        build_dominance_graph(layers)


def test_an_unreachable_reflexive_agent_is_refused():
    # seek_ore reaches only the guard and seek_crystal dominates nobody: wander is orphaned.
    layers = [
        reflexive_layer(),
        Layer("reactive", [SeekOre(dominates=["collision_guard"]), SeekCrystal(dominates=[])]),
    ]
    with pytest.raises(MindError, match="not reachable from the top layer: wander") as info:
        build_dominance_graph(layers)
    with pytest.raises(MindError, match="wander"):
        Mind(layers)
    fix = str(info.value)
    assert "wander (reflexive)" in fix
    assert "layer above (seek_crystal, seek_ore)" in fix
    assert 'dominates = [..., "wander"]' in fix and "remove" in fix


def test_an_unreachable_middle_agent_is_refused():
    layers = [
        reflexive_layer(),
        Layer("reactive", [SeekOre(), SeekCrystal()]),
        Layer("deliberative", [Planner(dominates=["seek_ore"])]),
    ]
    with pytest.raises(MindError, match="seek_crystal"):
        build_dominance_graph(layers)


def test_reachability_through_an_intermediate_layer_is_enough():
    layers = [
        reflexive_layer(),
        Layer("reactive", [SeekOre(), SeekCrystal(dominates=["wander"])]),
        Layer("deliberative", [Planner()]),
    ]
    graph = build_dominance_graph(layers)
    assert nx.descendants(graph, "planner") == {
        "seek_ore",
        "seek_crystal",
        "wander",
        "collision_guard",
    }
    assert set(graph.successors("seek_crystal")) == {"wander"}


def test_a_name_shared_across_layers_is_refused():
    layers = [
        Layer("reflexive", [Wander("twin"), CollisionGuard()]),
        Layer("reactive", [SeekOre("twin")]),
    ]
    with pytest.raises(MindError, match="'twin'"):
        build_dominance_graph(layers)


def test_graph_nodes_record_level_rank_and_class():
    graph = build_mind("reactive").graph
    assert graph.nodes["seek_ore"] == {"level": "reactive", "rank": 1, "cls": "SeekOre"}
    assert graph.nodes["wander"] == {"level": "reflexive", "rank": 0, "cls": "Wander"}
