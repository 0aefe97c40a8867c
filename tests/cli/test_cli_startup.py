"""The ``smca`` command starts without the heavy libraries: torch, gymnasium, Ray and
matplotlib load only where a command uses them (a tabular mind never needs torch)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("torch", "gymnasium", "ray", "matplotlib")

# Runs the installed console script itself and, as the process exits, says which heavy
# libraries it had imported.
PROBE = """
import atexit, runpy, sys
heavy = {heavy!r}
atexit.register(lambda: sys.__stderr__.write(
    "LOADED=" + ",".join(m for m in heavy if m in sys.modules) + "\\n"))
sys.argv = sys.argv[1:]
runpy.run_path(sys.argv[0], run_name="__main__")
"""


def loaded_by(tmp_path, *args: str) -> list[str]:
    script = Path(sys.executable).with_name("smca")
    if not script.exists():
        pytest.skip("the smca console script is not installed beside this Python")
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), str(script), *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=1800,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert done.returncode == 0, done.stderr
    (line,) = [x for x in done.stderr.splitlines() if x.startswith("LOADED=")]
    return [name for name in line.removeprefix("LOADED=").split(",") if name]


@pytest.mark.parametrize("args", [["--help"], ["run", "classic", "--help"], ["list"]])
def test_help_and_list_import_no_heavy_library(tmp_path, args):
    assert loaded_by(tmp_path, *args) == []


@pytest.mark.parametrize(
    "mind", ["reflexive", "reactive", "deliberative", "learning", "metacontrol", "metacognition"]
)
def test_a_classic_run_with_a_tabular_learner_never_imports_torch(tmp_path, mind):
    assert loaded_by(tmp_path, "run", "classic", "--mind", mind, "--cycles", "20") == []


def test_the_probe_sees_torch_where_a_command_uses_it(tmp_path):
    loaded = loaded_by(tmp_path, "run", "link", "--iterations", "1", "--slots", "3")
    assert "torch" in loaded


def test_the_library_imports_no_heavy_library():
    code = (
        "import sys, smca, smca.core, smca.learning, smca.checkpoint, smca.mindconfig, "
        "smca.minds, smca.testing\n"
        "from smca import Agent, Layer, Mind, Percept, Proposal, Move, build_mind\n"
        "from smca.learning import TabularQLearner, make_learner, register_learner\n"
        f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""
