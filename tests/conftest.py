"""Make the repository importable when pytest runs without an installed package; the
import graph that the structure tests read."""

from __future__ import annotations

import ast
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def module_name(path: Path, root: Path = ROOT, imported_as: str | None = None) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    if imported_as is not None:
        parts = (imported_as, *parts[1:])
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_imports(package: str, root: Path = ROOT, imported_as: str | None = None):
    """Module -> the modules of ``package`` (a folder of ``root``, imported under its own
    name or ``imported_as``) it imports (anywhere in the file, type checking and deferred
    imports too), as a ``networkx.DiGraph`` whose nodes keep their file (``path``)."""
    import networkx as nx

    graph = nx.DiGraph()
    files = (root / package).rglob("*.py")
    modules = {module_name(path, root, imported_as): path for path in files}
    for name, path in modules.items():
        graph.add_node(name, path=path)
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            for target in targets:
                if target in modules and target != name and not name.startswith(target + "."):
                    graph.add_edge(name, target)
    return graph


def import_circles(
    package: str, root: Path = ROOT, imported_as: str | None = None
) -> list[list[str]]:
    """The loops of imports among ``package``'s modules, each as its sorted modules, its
    packages' faces left out (a face only hands names on)."""
    import networkx as nx

    graph = package_imports(package, root, imported_as)
    faces = {name for name, path in graph.nodes(data="path") if path.name == "__init__.py"}
    loops = nx.simple_cycles(graph.subgraph(n for n in graph if n not in faces))
    return sorted(sorted(loop) for loop in loops)


@pytest.fixture
def imports_of() -> Callable[..., object]:
    """:func:`package_imports`, for the structure tests."""
    return package_imports


@pytest.fixture
def circles_of() -> Callable[..., list[list[str]]]:
    """:func:`import_circles`, for the structure tests."""
    return import_circles
