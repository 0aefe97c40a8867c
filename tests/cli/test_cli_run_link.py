"""``smca run link`` through the installed entry point."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize(
    ("arm", "preset"),
    [("qlearning", "paper"), ("madqrl", "tuned")],
)
def test_link_prints_efficiency_delivery_and_memory(smca, tmp_path, arm, preset):
    done = smca(
        "run",
        "link",
        "--arm",
        arm,
        "--preset",
        preset,
        "--iterations",
        "1",
        "--slots",
        "40",
        "--json",
        "link.json",
    )
    assert done.returncode == 0, done.stderr
    for metric in ("radio energy efficiency", "delivery ratio", "learner memory bytes"):
        assert metric in done.stdout
    summary = json.loads((tmp_path / "link.json").read_text())["summary"]
    assert summary["slots"] == 40 and summary["arm"] == arm
    assert (summary["learner_memory_bytes"] > 0) == (arm in ("qlearning", "madqrl"))
    assert summary["mean_power_level"] <= (10 if preset == "tuned" else 50)


def test_link_config_file_lays_over_the_preset(smca, tmp_path):
    (tmp_path / "link.toml").write_text("[radio]\nn_power_levels = 4\n")
    done = smca(
        "run",
        "link",
        "--arm",
        "full-power",
        "--config",
        "link.toml",
        "--iterations",
        "1",
        "--slots",
        "10",
        "--json",
        "s.json",
    )
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "s.json").read_text())["summary"]["mean_power_level"] == 4


def test_link_bad_input_exits_2(smca, tmp_path, capsys):
    from smca.cli import main  # what the console script runs, here without a new process

    with pytest.raises(SystemExit) as stop:
        main(["run", "link", "--arm", "sarsa"])
    assert stop.value.code == 2 and "sarsa" in capsys.readouterr().err
    (tmp_path / "link.toml").write_text("slotz = 3\n")
    done = smca("run", "link", "--config", "link.toml")
    assert done.returncode == 2 and "slotz" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
