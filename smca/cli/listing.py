"""``smca list``: the worlds, the ladder of minds, and every layer's agents."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.shell import WORLDS
from smca.core import LEVELS
from smca.minds import LADDER, build_mind


def add_parser(commands: Any) -> None:
    lister = commands.add_parser("list", help="list worlds, minds, layers and agents")
    lister.set_defaults(handler=list_everything)


def list_everything(args: argparse.Namespace, console: Console) -> int:
    worlds = Table(title="worlds")
    worlds.add_column("world")
    worlds.add_column("what it is")
    for name, text in WORLDS.items():
        worlds.add_row(name, text)
    console.print(worlds)

    minds = Table(title="minds (each holds every layer below it)")
    minds.add_column("mind")
    minds.add_column("layers")
    for name in LADDER:
        minds.add_row(name, " + ".join(build_mind(name).levels))
    console.print(minds)

    full = build_mind(LADDER[-1])
    agents = Table(title="layers and their agents")
    agents.add_column("layer")
    agents.add_column("agent")
    agents.add_column("class")
    agents.add_column("what it does")
    for level in LEVELS:
        if level not in full.levels:
            agents.add_row(level, "-", "-", "not built yet")
            continue
        for agent in full.layer(level):
            agents.add_row(level, agent.name, type(agent).__name__, agent.describe())
    console.print(agents)
    return 0
