"""``smca run field`` and ``smca experiment paper --quick`` through the entry point."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize(
    ("arm", "mind", "preset"),
    [("madqrl", None, "paper"), (None, "reactive", "tuned")],
)
def test_field_prints_efficiency_delivery_and_memory(smca, tmp_path, arm, mind, preset):
    args = ["run", "field", "--preset", preset, "--iterations", "1", "--slots", "15"]
    args += (
        ["--json", "f.json"] + (["--arm", arm] if arm else []) + (["--mind", mind] if mind else [])
    )
    done = smca(*args)
    assert done.returncode == 0, done.stderr
    for metric in ("radio energy efficiency", "delivery ratio", "learner memory bytes"):
        assert metric in done.stdout
    saved = json.loads((tmp_path / "f.json").read_text())
    summary = saved["summary"]
    assert summary["slots_per_iteration"] == 15 and saved["preset"] == preset
    assert (summary["learner_memory_bytes"] > 0) == (arm == "madqrl")
    assert summary["mind"] == (mind or "learning")


def test_field_bad_config_exits_2(smca, tmp_path):
    (tmp_path / "field.toml").write_text(
        'edges = [["sowing", "ploughing"], ["ploughing", "sowing"]]\n'
    )
    done = smca("run", "field", "--config", "field.toml")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "field.toml" in done.stderr


def test_paper_quick_runs_every_arm_and_says_it_decides_nothing(smca, tmp_path):
    done = smca("experiment", "paper", "--quick", "--out", "paper", "--workers", "1")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "paper"
    for name in (
        "paper_report.md",
        "paper_summary.json",
        "paper_runs.jsonl",
        "fig2_energy.png",
        "fig3_memory.png",
        "fig4_learning.png",
        "fig5_curves.png",
    ):
        assert (out / name).exists(), name
    report = (out / "paper_report.md").read_text()
    assert "make no claim about the paper" in report and "+55.88%" in report
    summary = json.loads((out / "paper_summary.json").read_text())
    assert summary["scenario"] == "field" and summary["n"] == 2 and summary["meta"]["quick"]
    arms = summary["arms"]
    assert arms == ["madqrl", "qlearning", "qlearning-compact", "full-power", "random", "oracle"]
    pair = summary["paired"]["madqrl"]["full-power"]["radio_energy_efficiency"]["10"]
    assert set(pair) >= {"diff", "low", "high", "p", "n", "p_holm", "q_bh", "family", "method"}
    assert all(b in summary["paired"][a] for a in arms for b in arms if a != b)
    assert summary["meta"]["run_cpu_seconds"] > 0 and "torch" in summary["meta"]["versions"]
    assert "no claim about the paper" in done.stdout
    assert "The field's headroom" in report and summary["field"]["headroom"]["window"]["n"] == 2


def test_paper_bad_input_exits_2(smca, tmp_path, monkeypatch, capsys):
    from smca.cli import main  # what the console script runs, here without a new process

    monkeypatch.chdir(tmp_path)
    assert main(["experiment", "paper", "--iterations", "25,fifty"]) == 2
    assert "--iterations" in capsys.readouterr().err
    assert main(["experiment", "paper", "--arms", "madqrl,sarsa"]) == 2
    assert "sarsa" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # nothing written
    (tmp_path / "p.toml").write_text("[link]\nslots = 0\n")
    done = smca("experiment", "paper", "--scenario", "link", "--config", "p.toml")
    assert done.returncode == 2 and "p.toml" in done.stderr and "slots" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_the_field_command_offers_every_arm_of_the_field():
    from fungus_world.field import FIELD_ARMS
    from smca.cli.field import FIELD_ARMS as OFFERED

    assert OFFERED == FIELD_ARMS
