"""``smca run field`` and ``smca experiment paper --quick`` through the entry point."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize(
    ("learner", "mind"), [(["--learner", "madqrl"], "learning"), ([], "reactive")]
)
def test_field_prints_bits_energy_success_and_memory(smca, tmp_path, learner, mind):
    done = smca(
        "run",
        "field",
        *learner,
        "--mind",
        mind,
        "--iterations",
        "1",
        "--slots",
        "15",
        "--json",
        "f.json",
    )
    assert done.returncode == 0, done.stderr
    for metric in ("delivered bits", "bits per joule", "success rate", "learner memory bytes"):
        assert metric in done.stdout
    summary = json.loads((tmp_path / "f.json").read_text())["summary"]
    assert summary["slots_per_iteration"] == 15
    assert (summary["learner_memory_bytes"] > 0) == (mind == "learning")


def test_field_bad_config_exits_2(smca, tmp_path):
    (tmp_path / "field.toml").write_text(
        'edges = [["sowing", "ploughing"], ["ploughing", "sowing"]]\n'
    )
    done = smca("run", "field", "--config", "field.toml")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "field.toml" in done.stderr


def test_paper_quick_writes_the_report_and_figures(smca, tmp_path):
    done = smca("experiment", "paper", "--quick", "--out", "paper", "--workers", "1")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "paper"
    for name in (
        "paper_report.md",
        "paper_summary.json",
        "fig2_energy_efficiency.png",
        "fig3_memory_bytes.png",
        "fig4_learning_efficiency.png",
        "memory_scaling.png",
        "memory_scaling.md",
        "paper_runs.jsonl",
    ):
        assert (out / name).exists(), name
    report = (out / "paper_report.md").read_text()
    assert "+41.19%" in report and "+55.88%" in report and "+23.18%" in report
    summary = json.loads((out / "paper_summary.json").read_text())
    assert set(summary["improvement"]) == {
        "energy_efficiency",
        "memory_bytes",
        "learning_efficiency",
    }
    assert "MADQRL" in done.stdout


def test_paper_rejects_bad_iterations(smca):
    done = smca("experiment", "paper", "--iterations", "25,fifty")
    assert done.returncode == 2 and "--iterations" in done.stderr
