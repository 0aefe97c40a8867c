"""``smca run link`` through the installed entry point."""

from __future__ import annotations

import json

import pytest


@pytest.mark.parametrize("learner", ["qlearning", "madqrl", "random"])
def test_link_prints_bits_energy_success_and_memory(smca, tmp_path, learner):
    done = smca(
        "run",
        "link",
        "--learner",
        learner,
        "--iterations",
        "1",
        "--slots",
        "40",
        "--json",
        "link.json",
    )
    assert done.returncode == 0, done.stderr
    for metric in ("delivered bits", "bits per joule", "success rate", "learner memory bytes"):
        assert metric in done.stdout
    summary = json.loads((tmp_path / "link.json").read_text())["summary"]
    assert summary["slots"] == 40
    assert (summary["learner_memory_bytes"] > 0) == (learner != "random")


def test_link_bad_input_exits_2(smca, tmp_path):
    assert smca("run", "link", "--learner", "sarsa").returncode == 2
    (tmp_path / "link.toml").write_text("slotz = 3\n")
    done = smca("run", "link", "--config", "link.toml")
    assert done.returncode == 2 and "slotz" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
