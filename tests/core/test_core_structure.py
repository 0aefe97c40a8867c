"""The shape of the architecture, read from its imports: the reference cycle imports
nothing of the batch engine, the architecture nothing of the worlds or the experiments,
no two modules import each other (directly or around a loop), and each layer package
exports at most about fifteen names."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import networkx as nx
import pytest

SMCA = Path(__file__).resolve().parents[2] / "smca"


def test_the_reference_cycle_imports_nothing_of_the_batch_engine(imports_of):
    graph = imports_of("smca")
    core = [n for n in graph if n.startswith("smca.core")]
    reached = set().union(*(nx.descendants(graph, n) for n in core))
    assert not {n for n in reached if n.startswith("smca.batch")}


def test_the_architecture_imports_no_world_and_no_experiment():
    for path in SMCA.rglob("*.py"):
        if "cli" in path.relative_to(SMCA).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom | ast.Import):
                names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
                names += [a.name for a in getattr(node, "names", [])]
                assert not any(n.startswith(("fungus_world", "smca_experiments")) for n in names), (
                    path
                )


def test_no_two_modules_import_each_other(circles_of):
    assert circles_of("smca") == []


@pytest.mark.parametrize(
    "package", ["reflexive", "reactive", "deliberative", "learning", "metacontrol", "metacognition"]
)
def test_each_layer_package_keeps_its_face_small(package):
    names = importlib.import_module(f"smca.{package}").__all__
    assert "standard_agents" in names and len(names) <= 15
