"""``smca graph``: the Additive Dominating Structure of a mind, as text, DOT or GraphML."""

from __future__ import annotations

import networkx as nx
import pytest


def test_text_lists_layers_top_first(smca):
    done = smca("graph", "--mind", "reactive")
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert out.index("[reactive]") < out.index("[reflexive]")
    assert "seek_ore (SeekOre) -> " in out and "collision_guard" in out


def test_dot_has_clusters_and_edges(smca):
    done = smca("graph", "--mind", "reactive", "--format", "dot")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith('digraph "reactive"')
    assert 'subgraph "cluster_reflexive"' in done.stdout
    assert '"seek_ore" -> "collision_guard";' in done.stdout


def test_graphml_round_trips_through_networkx(smca, tmp_path):
    done = smca("graph", "--mind", "reactive", "--format", "graphml", "--out", "mind.graphml")
    assert done.returncode == 0, done.stderr
    graph = nx.read_graphml(tmp_path / "mind.graphml")
    assert graph.nodes["seek_ore"]["level"] == "reactive"
    assert graph.has_edge("seek_ore", "wander")
    assert not graph.has_edge("wander", "seek_ore")


@pytest.mark.parametrize("args", [["--mind", "oracle"], ["--format", "png"]])
def test_bad_graph_flags_exit_2(smca, args):
    done = smca("graph", *args)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1
