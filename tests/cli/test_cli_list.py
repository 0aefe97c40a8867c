"""``smca list`` reads at 80 columns in a terminal: names whole on their own line, what
each is folded beneath, every line within the width; and it names the learner kinds
(registered ones too), the arms and the env ids."""

from __future__ import annotations

import argparse
import io
import re

import pytest
from rich.console import Console

from smca.cli.link import ARMS
from smca.cli.listing import list_everything
from smca.minds import LADDER, build_mind

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def terminal_lines(smca, columns: int) -> list[str]:
    done = smca("list", env={"FORCE_COLOR": "1", "COLUMNS": str(columns)})
    assert done.returncode == 0, done.stderr
    return [ANSI.sub("", line).rstrip() for line in done.stdout.splitlines()]


@pytest.mark.parametrize("columns", [80, 120])
def test_a_terminal_listing_fits_its_width_with_every_name_whole(smca, columns):
    lines = terminal_lines(smca, columns)
    assert max(len(line) for line in lines) <= columns
    assert len(lines) < 260  # one line per name, its text folded beneath: not letter by letter
    words = [set(line.split()) for line in lines]
    for agent in build_mind(LADDER[-1]).agents():
        assert any({agent.name, type(agent).__name__} <= w for w in words), agent.name
    for name in (*LADDER, *ARMS, "qlearning", "madqrl", "fungus_world/Classic-v0", "classic"):
        assert any(name in w for w in words), name


def test_at_80_columns_the_agents_text_folds_beneath_their_names(smca):
    lines = terminal_lines(smca, 80)
    (seeker,) = [i for i, line in enumerate(lines) if " seek_standard_fungus " in line]
    assert lines[seeker].split() == ["reactive", "seek_standard_fungus", "SeekStandardFungus"]
    assert lines[seeker + 1].startswith("      Eats standard fungus")
    assert any(
        line.strip().startswith("tunable: avoid=") for line in lines[seeker + 1 : seeker + 4]
    )


def test_a_wide_terminal_puts_the_text_beside_the_names(smca):
    lines = terminal_lines(smca, 200)
    (seeker,) = [line for line in lines if " seek_standard_fungus " in line]
    assert "Eats standard fungus" in seeker


def test_piped_lists_learner_kinds_arms_and_env_ids_one_a_line(smca):
    done = smca("list")
    lines = done.stdout.splitlines()
    for title in ("learner kinds", "arms of smca run link", "RL environments"):
        assert any(line.startswith(title) for line in lines), title
    for arm in ARMS:
        assert any(line.split()[:1] == [arm] for line in lines), arm
    assert any("fungus_world/Classic-v0" in line and "FungusWorldEnv" in line for line in lines)
    assert any("fungus_world.envs.env()" in line for line in lines)


def test_a_registered_learner_kind_is_listed(monkeypatch):
    import smca.learning.registry as registry

    monkeypatch.setattr(registry, "_REGISTERED", dict(registry._REGISTERED))

    @registry.register_learner("listed_bandit")
    class ListedBandit:
        """A bandit registered for this test."""

        act = greedy = observe = begin_episode = q_values = lambda self, *a: None
        memory_bytes = memory_breakdown = save = load = lambda self, *a: None

    out = io.StringIO()
    console = Console(file=out, width=80, force_terminal=True, color_system=None)
    assert list_everything(argparse.Namespace(), console) == 0
    text = out.getvalue()
    assert "listed_bandit" in text and "ListedBandit" in text and "registered" in text
    assert max(len(line) for line in text.splitlines()) <= 80
