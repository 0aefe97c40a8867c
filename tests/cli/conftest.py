"""Run the real ``smca`` console script, as a user would."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def smca_command() -> list[str]:
    beside = Path(sys.executable).with_name("smca")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("smca")
    if found:
        return [found]
    pytest.skip("the smca console script is not installed (pip install -e .)")


@pytest.fixture
def smca(tmp_path):
    """``smca(*args)`` runs the command in a scratch folder and returns the finished process
    (``env=`` adds environment variables)."""

    def run(
        *args: str, timeout: float = 1800, env: dict[str, str] | None = None
    ) -> subprocess.CompletedProcess[str]:
        env = {**os.environ, "COLUMNS": "200", "MPLBACKEND": "Agg", **(env or {})}
        return subprocess.run(
            [*smca_command(), *args],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
        )

    return run
