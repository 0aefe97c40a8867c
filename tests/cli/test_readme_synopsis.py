"""The README's command-line synopsis names every flag of every command, and only real ones:
a flag added to a parser and left out of the README (or dropped from one and left in) fails
here instead of surprising a reader."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from smca.cli import build_parser

README = Path(__file__).resolve().parents[2] / "README.md"
UNLISTED = {"--help", "--debug"}
"""Every command has them; the synopsis names them once, in its last lines."""
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]*")


def synopsis() -> dict[str, set[str]]:
    """Command ("run link", "experiment paper", "graph", ...) -> the flags the README's
    synopsis block names for it (a command's entry runs until the next ``smca`` line)."""
    text = README.read_text(encoding="utf-8")
    start = text.index("## The command line")
    block = text[text.index("```", start) + 3 :]
    block = block[: block.index("```")]
    commands: dict[str, set[str]] = {}
    current: str | None = None
    for line in block.splitlines():
        code = line.split("#", 1)[0]
        if code.startswith("smca "):
            words = code.split()[1:]
            name = [w for w in words[:2] if re.fullmatch(r"[a-z][a-z-]*", w)]
            if not name:  # ``smca --help``: what every command has
                current = None
                continue
            current = " ".join(name[:2] if name[0] in ("run", "experiment") else name[:1])
            commands.setdefault(current, set())
        if current is not None:
            commands[current] |= set(FLAG.findall(code))
    return commands


def leaves(parser: argparse.ArgumentParser, prefix: str = "") -> dict[str, set[str]]:
    """Command -> the long flags its parser accepts (aliases of one option as one: the
    first long name)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            out: dict[str, set[str]] = {}
            for name, sub in action.choices.items():
                out |= leaves(sub, f"{prefix} {name}".strip())
            return out
    flags = set()
    for action in parser._actions:
        longs = [s for s in action.option_strings if s.startswith("--")]
        if longs:
            flags.add(longs[0])
    return {prefix: flags}


PARSED = leaves(build_parser())


def test_the_synopsis_lists_every_command():
    assert set(synopsis()) == set(PARSED)


@pytest.mark.parametrize("command", sorted(PARSED))
def test_the_synopsis_names_every_flag_of_a_command_and_no_other(command):
    listed = synopsis()[command]
    accepted = PARSED[command] - UNLISTED
    assert accepted - listed == set(), f"the README leaves out {sorted(accepted - listed)}"
    assert listed - PARSED[command] == set(), f"the README names {sorted(listed - accepted)}"


def test_the_flags_every_command_has_are_there_and_named_in_the_readme():
    text = README.read_text(encoding="utf-8")
    assert all(UNLISTED <= flags for flags in PARSED.values())
    assert all(flag in text for flag in UNLISTED)
