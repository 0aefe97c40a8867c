"""The ladder of six cumulative minds (the Additive part of the ADS) and the top-down
decision trace of the highest one (the Dominating part), in the classic world."""

from __future__ import annotations

from itertools import pairwise

import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import LEVELS, level_rank, to_dot, to_graphml, to_text, validate_dominance_graph
from smca.minds import LADDER, build_mind

PAIRS = list(pairwise(LADDER))


def names(mind):
    return [agent.name for agent in mind.agents()]


def test_the_ladder_is_the_six_levels_bottom_up():
    assert (
        LADDER
        == LEVELS
        == (
            "reflexive",
            "reactive",
            "deliberative",
            "learning",
            "metacontrol",
            "metacognition",
        )
    )
    for index, name in enumerate(LADDER):
        mind = build_mind(name)
        assert mind.levels == list(LADDER[: index + 1])
        assert mind.level == name == mind.name


@pytest.mark.parametrize(("lower", "higher"), PAIRS)
def test_each_mind_is_the_one_below_plus_one_layer(lower, higher):
    low, high = build_mind(lower), build_mind(higher)
    assert high.levels == [*low.levels, higher]
    assert set(names(low)) < set(names(high))
    # the shared layers are the same agents, of the same classes, in the same order
    for level in low.levels:
        assert [(a.name, type(a)) for a in low.layer(level)] == [
            (a.name, type(a)) for a in high.layer(level)
        ]
    # what the lower mind may dominate, the higher one may too: layers are added, not rewritten
    assert set(low.graph.edges) <= set(high.graph.edges)
    added = set(names(high)) - set(names(low))
    assert added == {a.name for a in high.layer(higher)}


@pytest.mark.parametrize("name", LADDER)
def test_every_minds_dominance_graph_validates(name):
    mind = build_mind(name)
    graph = mind.graph
    validate_dominance_graph(graph)  # raises MindError otherwise
    assert set(graph) == set(names(mind))
    for source, target in graph.edges:
        assert level_rank(graph.nodes[target]["level"]) < level_rank(graph.nodes[source]["level"])
    text, dot, graphml = to_text(graph), to_dot(graph, name), to_graphml(graph)
    assert text.splitlines()[0] == f"[{name}]"  # top layer first
    assert "collision_guard" in text and "collision_guard" in dot and "collision_guard" in graphml


def test_the_top_layers_dominate_their_named_controllers():
    graph = build_mind("metacognition").graph
    assert set(graph.successors("affect_norms")) == {
        "bdi_cure",
        "bdi_eat",
        "bdi_explore",
        "q_learner",
        "value_learner",
    }
    assert "bdi_eat" in set(graph.successors("q_learner"))
    assert "bdi_explore" in set(graph.successors("metacomprehension"))
    assert "affect_norms" in set(graph.successors("schema_training"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_metacognition_trace_runs_top_down_with_a_reason_for_every_choice(seed):
    """What ``smca run classic --mind metacognition --trace`` prints, checked cycle by cycle."""
    world = FungusWorld(WorldConfig(), seed=seed)
    world.reset()
    mind = build_mind("metacognition", seed=seed, record_trace=True)
    run_minds(world, [mind], cycles=30, batch=False)
    assert [t.cycle for t in mind.trace] == list(range(30))
    tops = set()
    for trace in mind.trace:
        entries = trace.entries
        assert entries, f"cycle {trace.cycle} left no trace"
        ranks = [level_rank(e.level) for e in entries]
        assert ranks == sorted(ranks, reverse=True), str(trace)  # top layer first
        assert all(e.agent and e.choice and e.reason.strip() for e in entries), str(trace)
        assert entries[-1].agent == "collision_guard"  # the guard always has the last word
        assert trace.dominant is entries[0]
        assert entries[0].level in ("metacognition", "metacontrol")
        tops.add(entries[0].level)
        # each layer's dominating agent hands control to the agent that acts next
        for entry, after in pairwise(entries):
            if entry.choice.startswith("select "):
                assert after.agent == entry.choice.removeprefix("select "), str(trace)
        by_level = trace.by_level()
        assert list(by_level) == [e.level for e in entries if e is by_level[e.level]]
        assert trace.action is not None and trace.action.move.name in str(trace)
        # thinking costs: deliberative 0.1 always, metacontrol 0.1 when it was consulted
        consulted = 0.2 if "metacontrol" in by_level else 0.1
        assert trace.decision_cost == pytest.approx(consulted)
    assert "metacontrol" in tops
