"""examples/sb3_classic.py: Stable-Baselines3's PPO trains on Classic-v0 as it is (run here
with a small budget, where SB3 is installed)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3", reason="stable-baselines3 is not installed")
pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")

ROOT = Path(__file__).resolve().parents[2]


def test_ppo_trains_briefly_and_is_evaluated_beside_random():
    done = subprocess.run(
        [sys.executable, "examples/sb3_classic.py", "--steps", "256", "--episodes", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    assert lines[0] == "PPO trained 256 steps on fungus_world/Classic-v0 (12 x 12, 200 cycles)"
    assert lines[1].strip().startswith("PPO     mean return")
    assert lines[2].strip().startswith("random  mean return")
    lives = [float(line.split("life")[1].split()[0]) for line in lines[1:3]]
    assert all(1 <= life <= 200 for life in lives)
