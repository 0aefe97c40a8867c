"""``smca experiment ...`` through the installed entry point."""

from __future__ import annotations

import json

from smca_experiments.ladder_map import GRID, UPPER_LAYERS, load_grid

from smca.minds import LADDER


def test_ladder_rejects_address_without_ray(smca):
    done = smca("experiment", "ladder", "--address", "127.0.0.1:6379")
    assert done.returncode == 2
    assert "--executor ray" in done.stderr


def test_ladder_runs_in_a_world_file_prints_intervals_and_pairs_each_mind_with_the_one_below(
    smca, tmp_path
):
    (tmp_path / "scarce.toml").write_text("food_abundance = 0.5\nfood_regrowth = 0.0\n")
    done = smca(
        "experiment", "ladder", "--seeds", "2", "--cycles", "30", "--train-episodes", "1",
        "--world", "scarce.toml", "--out", "lad", "--workers", "1",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "scarce.toml" in done.stdout and "paired" in done.stdout
    assert "reactive" in done.stdout and "[" in done.stdout
    for name in ("ladder_summary.csv", "ladder_summary.json", "ladder.png", "ladder_runs.jsonl"):
        assert (tmp_path / "lad" / name).exists()
    summary = json.loads((tmp_path / "lad" / "ladder_summary.json").read_text())
    assert summary["world"] == {"food_abundance": 0.5, "food_regrowth": 0.0}
    assert set(summary["comparisons"]) == {
        "reactive", "deliberative", "learning", "metacontrol", "metacognition",
    }  # fmt: skip
    assert set(summary["comparisons"]["learning"]) == {"life_expectancy", "efficiency"}
    record = json.loads((tmp_path / "lad" / "ladder_runs.jsonl").read_text().splitlines()[0])
    assert record["config"]["world"] == {"food_abundance": 0.5, "food_regrowth": 0.0}


def test_ladder_refuses_a_bad_world_file_before_running(smca, tmp_path):
    (tmp_path / "bad.toml").write_text("clusters = -1\n")
    done = smca("experiment", "ladder", "--world", "bad.toml", "--out", "lad")
    assert done.returncode == 2
    assert "clusters" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "lad").exists()


def test_ladder_map_quick_through_the_cli(smca, tmp_path):
    done = smca("experiment", "ladder-map", "--quick", "--out", "map", "--workers", "2")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "map"
    summary = json.loads((out / "ladder_map.json").read_text())
    grid = load_grid(GRID)
    assert [c["name"] for c in summary["conditions"]] == [c.name for c in grid.conditions]
    assert summary["seeds"] == grid.quick.seeds
    for condition in summary["conditions"]:
        assert set(condition) >= {"name", "world", "default", "comparisons"}
        for layer in UPPER_LAYERS:
            for metric in ("life_expectancy", "efficiency"):
                assert set(condition["comparisons"][layer][metric]) >= {"diff", "low", "high", "p"}
    lines = (out / "ladder_map_runs.jsonl").read_text().splitlines()
    assert len(lines) == len(grid.conditions) * len(LADDER) * grid.quick.seeds
    assert (out / "ladder_map.md").read_text().count("###") >= len(grid.conditions)
    assert (out / "ladder_map.png").stat().st_size > 5000
    # a quick map marks everything quick and claims nothing
    assert "QUICK RUN" in done.stdout and "no layer is said to win" in done.stdout
    assert "wins in" not in done.stdout and "*" not in done.stdout
    report = (out / "ladder_map.md").read_text()
    assert "Quick run" in report and "**+" not in report and "**-" not in report
