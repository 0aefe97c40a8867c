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

    write_registry(tmp_path, method="sign-flip")  # the family changed after the run
    refused = smca("experiment", "confirm", "--claims", str(registry), "--out", "out")
    assert refused.returncode == 2
    assert len(refused.stderr.strip().splitlines()) == 1
    assert "family 'tiny' made under another definition" in refused.stderr
    assert "Traceback" not in refused.stderr
    assert (tmp_path / "out" / "confirm_runs.jsonl").read_text().splitlines() == runs


OTHER = """
[families.other]
description = "{description}"
n = 3

[[claims]]
id = "deliberative-lives-longer"
family = "other"
statement = "The deliberative mind outlives the reactive one."
experiment = "ladder"
a = "deliberative"
b = "reactive"
metric = "life_expectancy"
direction = "greater"
"""


def test_an_edit_of_one_family_leaves_the_records_of_another_reused(smca, tmp_path):
    registry = tmp_path / "claims.toml"
    tiny = TINY.format(grid=GRID.as_posix(), method="t")
    registry.write_text(tiny + OTHER.format(description="Declared, not yet run."))
    only_tiny = ("--only", "reactive-lives-longer,reflexive-collects-more")
    confirm = ("experiment", "confirm", "--claims", str(registry), "--out", "out")
    done = smca(*confirm, *only_tiny, "--workers", "1")
    assert done.returncode == 0, done.stderr
    runs_file = tmp_path / "out" / "confirm_runs.jsonl"
    runs = runs_file.read_text().splitlines()
    assert {json.loads(line)["config"]["family"] for line in runs} == {"tiny"}

    # The other family is edited (its description, its n) before any of its runs.
    registry.write_text(tiny + OTHER.format(description="Edited.").replace("n = 3", "n = 2"))
    again = smca(*confirm, *only_tiny, "--workers", "1")
    assert again.returncode == 0, again.stderr
    assert runs_file.read_text().splitlines() == runs  # tiny's records reused, none rerun

    # Running the other family alone still reports tiny's claims from their records.
    other = smca(*confirm, "--only", "deliberative-lives-longer", "--workers", "1")
    assert other.returncode == 0, other.stderr
    lines = runs_file.read_text().splitlines()
    assert lines[: len(runs)] == runs and len(lines) == len(runs) + 2 * 2
    summary = json.loads((tmp_path / "out" / "confirmation.json").read_text())
    assert summary["selected"] == ["deliberative-lives-longer"]
    assert summary["reused"] == ["reactive-lives-longer", "reflexive-collects-more"]
    assert {row["id"] for row in summary["claims"]} == {
        "reactive-lives-longer",
        "reflexive-collects-more",
        "deliberative-lives-longer",
    }
    assert summary["declared_not_run"] == []
    assert summary["families"]["tiny"]["hash"] != summary["families"]["other"]["hash"]
    report = (tmp_path / "out" / "confirmation.md").read_text()
    assert "Reused from earlier runs in this folder: reactive-lives-longer" in report

    # Now tiny itself changes: its records are refused, in one line, and nothing is lost.
    registry.write_text(tiny.replace("n = 4", "n = 5") + OTHER.format(description="Edited."))
    refused = smca(*confirm, *only_tiny)
    assert refused.returncode == 2, refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    assert "family 'tiny' made under another definition" in refused.stderr
    assert runs_file.read_text().splitlines() == lines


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
