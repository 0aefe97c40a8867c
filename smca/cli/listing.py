"""``smca list``: the worlds, the ladder of minds, and every layer's agents with their
tunable parameters. In a terminal, tables; piped, plain aligned text in which every name
is whole and every agent is one line (its tunable parameters on the next), for grep."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from rich.console import Console
from rich.table import Table
from rich.text import Text

from smca.cli.shell import WORLDS
from smca.core import LEVELS, Agent
from smca.minds import LADDER, build_mind

Row = tuple[str, ...]


def add_parser(commands: Any) -> None:
    lister = commands.add_parser("list", help="list worlds, minds, layers and agents")
    lister.set_defaults(handler=list_everything)


def list_everything(args: argparse.Namespace, console: Console) -> int:
    minds = [(name, " + ".join(build_mind(name).levels)) for name in LADDER]
    full = build_mind(LADDER[-1])
    agents: list[tuple[Row, str]] = []
    for level in LEVELS:
        if level not in full.levels:
            agents.append(((level, "-", "-", "not built yet"), ""))
            continue
        for agent in full.layer(level):
            row = (level, agent.name, type(agent).__name__, agent.describe())
            agents.append((row, tunables(agent)))
    sections = [
        ("worlds", ("world", "what it is"), [(row, "") for row in WORLDS.items()]),
        ("minds (each holds every layer below it)", ("mind", "layers"), [(m, "") for m in minds]),
        (
            "layers and their agents, in priority order",
            ("layer", "agent", "class", "what it does"),
            agents,
        ),
    ]
    show = tables if console.is_terminal else plain_text
    for title, header, rows in sections:
        show(console, title, header, rows)
    return 0


def tunables(agent: Agent) -> str:
    """``name=value`` of each parameter a higher layer may change at run time."""
    return ", ".join(f"{key}={value}" for key, value in agent.parameters().items())


def tables(console: Console, title: str, header: Row, rows: Sequence[tuple[Row, str]]) -> None:
    table = Table(title=title)
    for index, name in enumerate(header):
        last = index == len(header) - 1
        width = None if last else max(len(name), *(len(row[index]) for row, _ in rows))
        table.add_column(name, no_wrap=not last, min_width=width, overflow="fold")
    with_parameters = any(parameters for _, parameters in rows)
    if with_parameters:
        table.add_column("tunable parameters", overflow="fold")
    for row, parameters in rows:
        cells = [Text(cell) for cell in row]
        table.add_row(*cells, *([Text(parameters or "-")] if with_parameters else []))
    console.print(table)


def plain_text(console: Console, title: str, header: Row, rows: Sequence[tuple[Row, str]]) -> None:
    widths = [max(len(row[i]) for row, _ in rows) for i in range(len(header) - 1)]
    lines = [title]
    for row, parameters in rows:
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=False)]
        lines.append("  " + "  ".join([*cells, row[-1]]))
        if parameters:
            lines.append("  " + " " * (sum(widths) + 2 * len(widths)) + f"tunable: {parameters}")
    console.print("\n".join(lines) + "\n", markup=False, highlight=False, soft_wrap=True)
