"""Flags mean what they say: ``--cycles`` sets the run's limit, flags that act only beside
another are refused without it, and no file option takes an empty name."""

from __future__ import annotations

import argparse
import json

import pytest

from smca.cli import build_parser
from smca.cli.shell import FILE_METAVARS

IMMORTAL = "base_cost = 0.0\nmove_cost = 0.0\ncharge_decision_cost = false\n"
"""A world where no robot ever dies, so a run lasts exactly its limit."""


def refused(done) -> str:
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def test_cycles_beyond_max_cycles_run_that_many(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL)
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "620", "--json", "out.json")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out.json").read_text())["summary"]
    assert summary["cycles"] == 620 and summary["life_expectancy_mean"] == 620


def test_cycles_below_max_cycles_stop_there(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL + "max_cycles = 900\n")
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "30", "--json", "o.json")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "o.json").read_text())["summary"]["cycles"] == 30


def test_without_cycles_the_world_config_sets_the_limit(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL + "max_cycles = 40\n")
    done = smca("run", "classic", "--config", "world.toml", "--json", "o.json")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "o.json").read_text())["summary"]["cycles"] == 40


def test_the_live_header_shows_the_runs_limit(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL)
    live = ("--live", "--delay", "0", "--every", "300")
    done = smca(
        "run", "classic", "--config", "world.toml", "--cycles", "600", *live,
        env={"FORCE_COLOR": "1", "COLUMNS": "120"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "cycle 600/600" in done.stdout and "/500" not in done.stdout
    assert "cycle 300/600" in done.stdout and "cycle 299/600" not in done.stdout


def test_text_snapshots_follow_every_up_to_the_last_cycle(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL)
    done = smca(
        "run", "classic", "--config", "world.toml", "--cycles", "550", "--live", "--every", "275"
    )
    assert done.returncode == 0, done.stderr
    cycles = [line for line in done.stdout.splitlines() if line.startswith("cycle ")]
    assert cycles == ["cycle 0", "cycle 275", "cycle 550"]


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--every", "10"], "--every"),
        (["--delay", "1"], "--delay"),
        (["--delay", "0", "--every", "5"], "--every"),
        (["--cycles", "0"], "--cycles"),
    ],
)
def test_flags_that_would_be_ignored_are_refused(smca, flags, named):
    assert named in refused(smca("run", "classic", *flags))


def _file_options(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()):
    """(command words, option) of every option of every command that names a file."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, command in action.choices.items():
                yield from _file_options(command, (*path, name))
        elif action.metavar in FILE_METAVARS:
            yield path, action.option_strings[0]


FILE_OPTIONS = sorted(set(_file_options(build_parser())))


def test_every_file_option_is_found():
    options = {option for _, option in FILE_OPTIONS}
    assert {"--json", "--config", "--mind-config", "--save", "--load", "--out"} <= options
    assert ("run", "classic") in {path for path, _ in FILE_OPTIONS}


@pytest.mark.parametrize(("path", "option"), FILE_OPTIONS)
def test_an_empty_file_name_is_refused(path, option, capsys):
    with pytest.raises(SystemExit) as stopped:
        build_parser().parse_args([*path, option, ""])
    assert stopped.value.code == 2
    assert f"argument {option}" in capsys.readouterr().err


def test_an_empty_file_name_is_refused_by_the_command(smca):
    line = refused(smca("run", "classic", "--json", ""))
    assert "--json" in line and "empty" in line


@pytest.mark.parametrize("arm", ["full-power", "random"])
def test_a_link_arm_without_a_learner_shows_none(smca, tmp_path, arm):
    done = smca(
        "run", "link", "--arm", arm, "--iterations", "1", "--slots", "3", "--json", "o.json"
    )
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "o.json").read_text())["summary"]["learner"] is None
    rows = [[c.strip() for c in line.strip("│").split("│")] for line in done.stdout.splitlines()]
    assert ["learner", "none", ""] in rows and "madqrl" not in done.stdout
