"""The ladder experiment: minds over seeds, summaries on disk, resumable."""

from __future__ import annotations

import csv
import json

from experiments.ladder import ladder_specs, run_ladder, run_one


def test_one_run_is_deterministic_and_measures_the_robot():
    spec = ladder_specs(["reactive"], seeds=1, cycles=60, root_seed=3, train_episodes=1)[0]
    first, second = run_one(spec), run_one(spec)
    assert first == second
    assert 0 < first["life_expectancy"] <= 60
    assert 0.0 <= first["efficiency"] <= 1.0


def test_sweep_writes_summaries_and_resumes(tmp_path):
    result = run_ladder(
        tmp_path, minds=["reflexive", "reactive"], seeds=3, cycles=40, workers=1, progress=False
    )
    assert set(result["minds"]) == {"reflexive", "reactive"}
    summary = json.loads((tmp_path / "ladder_summary.json").read_text())
    assert summary["minds"]["reactive"]["life_expectancy"]["n"] == 3
    rows = list(csv.DictReader((tmp_path / "ladder_summary.csv").open()))
    assert [row["mind"] for row in rows] == ["reflexive", "reactive"]
    assert (tmp_path / "ladder.png").stat().st_size > 1000
    lines = (tmp_path / "ladder_runs.jsonl").read_text().splitlines()
    assert len(lines) == 6
    again = run_ladder(
        tmp_path, minds=["reflexive", "reactive"], seeds=3, cycles=40, workers=1, progress=False
    )
    assert again["minds"] == result["minds"]
    assert len((tmp_path / "ladder_runs.jsonl").read_text().splitlines()) == 6
