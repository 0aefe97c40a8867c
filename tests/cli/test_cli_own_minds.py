"""``smca experiment ladder`` and ``ladder-map`` with ``--mind-config``: a researcher's own
minds swept beside the standard ones through the real command."""

from __future__ import annotations

import json
from pathlib import Path

from smca.minds import LADDER

GOLD = Path(__file__).resolve().parents[2] / "examples" / "gold_digger.toml"
TINY_GRID = """
[quick]
seeds = 2
cycles = 30
train_episodes = 0

[[conditions]]
name = "plain"
default = true

[[conditions]]
name = "lean"
world = { food_abundance = 0.5 }
"""


def test_the_cli_ladder_takes_own_minds_and_refuses_mistakes_in_one_line(smca, tmp_path):
    (tmp_path / "reactive.toml").write_text('name = "reactive"\nbase = "reactive"\n')
    done = smca("experiment", "ladder", "--mind-config", "reactive.toml", "--out", "o")
    assert done.returncode == 2 and "'reactive' is taken" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    done = smca("experiment", "ladder", "--minds", "none", "--out", "o")
    assert done.returncode == 2 and "--mind-config" in done.stderr
    done = smca("experiment", "ladder", "--minds", "reactiv", "--out", "o")
    assert done.returncode == 2 and "--minds" in done.stderr
    assert not (tmp_path / "o").exists()


def test_the_cli_ladder_map_sweeps_own_minds_beside_the_six(smca, tmp_path):
    (tmp_path / "grid.toml").write_text(TINY_GRID)
    (tmp_path / "gold.toml").write_text(GOLD.read_text())
    done = smca(
        "experiment", "ladder-map", "--quick", "--grid", "grid.toml", "--mind-config",
        "gold.toml", "--out", "map", "--workers", "2",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "map" / "ladder_map.json").read_text())
    assert summary["own_minds"] == {"gold_digger": {"source": "gold.toml", "against": "reactive"}}
    for condition in summary["conditions"]:
        assert set(condition["minds"]) == {*LADDER, "gold_digger"}
        paired = condition["own_comparisons"]["gold_digger"]
        assert paired["against"] == "reactive" and paired["life_expectancy"]["n"] == 2
    report = (tmp_path / "map" / "ladder_map.md").read_text()
    assert "### gold_digger - reactive (from `gold.toml`)" in report
    assert "gold_digger" in done.stdout
    lines = (tmp_path / "map" / "ladder_map_runs.jsonl").read_text().splitlines()
    assert len(lines) == 2 * 2 * (len(LADDER) + 1)
