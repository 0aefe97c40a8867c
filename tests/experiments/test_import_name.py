"""The experiment code imports as ``smca_experiments``: a user's own ``experiments`` is theirs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from smca.files.documents import tomllib

ROOT = Path(__file__).parents[2]


def test_every_package_folder_is_listed_in_pyproject() -> None:
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(setuptools["packages"])
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for top in ("smca", "fungus_world")
        for init in (ROOT / top).rglob("__init__.py")
    }
    assert found - listed == set(), "add these packages to pyproject.toml"
    assert "smca_experiments" in listed


def test_a_users_own_experiments_package_does_not_shadow_ours(tmp_path: Path) -> None:
    own = tmp_path / "experiments"
    own.mkdir()
    (own / "__init__.py").write_text("MINE = True\n")
    code = (
        "import experiments, smca_experiments\n"
        "assert experiments.MINE\n"
        "from smca_experiments import run_sweep, spawn_seeds\n"
        "assert callable(run_sweep) and len(spawn_seeds(0, 2)) == 2\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, timeout=1800)
