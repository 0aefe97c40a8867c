"""``smca experiment confirm`` through the real entry point, on a tiny registry."""

from __future__ import annotations

import json
from pathlib import Path

GRID = Path(__file__).resolve().parents[2] / "experiments" / "ladder_grid.toml"

TINY = """
[seeds]
confirmation_root = 777
development_roots = [0, 1]
checked_per_root = 20

[experiments.ladder]
cycles = 25
train_episodes = 0
grid = "{grid}"

[families.tiny]
description = "Two claims on short lives."
n = 4
method = "{method}"

[[claims]]
id = "reactive-lives-longer"
family = "tiny"
statement = "The reactive mind outlives the reflexive one."
experiment = "ladder"
a = "reactive"
b = "reflexive"
metric = "life_expectancy"
direction = "greater"

[[claims]]
id = "reflexive-collects-more"
family = "tiny"
statement = "The reflexive mind collects more than the reactive one."
experiment = "ladder"
a = "reflexive"
b = "reactive"
metric = "resources_collected"
direction = "greater"
"""


def write_registry(folder: Path, method: str = "t") -> Path:
    path = folder / "claims.toml"
    path.write_text(TINY.format(grid=GRID.as_posix(), method=method))
    return path


def test_confirm_runs_resumes_and_refuses_another_registry(smca, tmp_path):
    registry = write_registry(tmp_path)
    done = smca(
        "experiment", "confirm", "--claims", str(registry), "--out", "out", "--workers", "1"
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "confirmation.json").read_text())
    rows = {row["id"]: row for row in summary["claims"]}
    assert set(rows) == {"reactive-lives-longer", "reflexive-collects-more"}
    for row in rows.values():
        for field in (
            "n",
            "diff",
            "low",
            "high",
            "percent_of_baseline",
            "d_z",
            "p",
            "p_holm",
            "q_bh",
            "verdict",
        ):
            assert field in row
        assert row["n"] == 4 and row["m"] == 2 and row["p_holm"] >= row["p"]
    assert summary["registry"]["committed"] is False  # a scratch file: not declared
    report = (tmp_path / "out" / "confirmation.md").read_text()
    assert "n = 4 paired seeds" in report and "Holm" in report and "not declared" in report
    runs = (tmp_path / "out" / "confirm_runs.jsonl").read_text().splitlines()
    assert len(runs) == 8  # two minds x four seeds, shared by both claims
    assert {json.loads(line)["seed"] for line in runs} == set(summary_seeds(777, 4))

    again = smca(
        "experiment", "confirm", "--claims", str(registry), "--out", "out", "--workers", "1"
    )
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "out" / "confirm_runs.jsonl").read_text().splitlines() == runs

    write_registry(tmp_path, method="sign-flip")  # the registry changed after the run
    refused = smca("experiment", "confirm", "--claims", str(registry), "--out", "out")
    assert refused.returncode == 2
    assert len(refused.stderr.strip().splitlines()) == 1
    assert "another claims registry" in refused.stderr and "Traceback" not in refused.stderr
    assert (tmp_path / "out" / "confirm_runs.jsonl").read_text().splitlines() == runs


def test_confirm_refuses_an_unknown_claim_and_a_bad_registry(smca, tmp_path):
    registry = write_registry(tmp_path)
    unknown = smca("experiment", "confirm", "--claims", str(registry), "--only", "nope")
    assert unknown.returncode == 2 and "no claim 'nope'" in unknown.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.format(grid=GRID.as_posix(), method="bayes"))
    refused = smca("experiment", "confirm", "--claims", str(bad))
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()


def summary_seeds(root: int, n: int) -> list[int]:
    from smca_experiments.specs import spawn_seeds

    return spawn_seeds(root, n)
