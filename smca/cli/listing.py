"""``smca list``: what a run can name: the worlds, the ladder of minds, every layer's agents
with their tunable parameters, the learner kinds (registered ones included), the arms of
the radio scenarios and the RL env ids.

Every entry is one line, its name first and whole, with what it is beside it; an agent's
tunable parameters follow on the next line. In a terminal, the text after the name wraps
at the terminal's width under a hanging indent (80 columns read as well as 200); piped
(``smca list | grep seek_``), lines are never wrapped.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rich.console import Console
from rich.padding import Padding
from rich.table import Table
from rich.text import Text

from smca.cli.link import ARMS
from smca.cli.shell import WORLDS
from smca.core import LEVELS, Agent
from smca.minds import LADDER, build_mind

LEARNERS = {
    "qlearning": "TabularQLearner (smca.learning.tabular): a Q-table over a quantised observation",
    "madqrl": "MADQRLLearner (smca.learning.madqrl): the paper's CNN deep Q-learner (torch)",
}
"""What each built-in learner kind is (said here, so listing them imports no torch)."""

ARM_TEXT = {
    "madqrl": "MADQRL: A's power and B's moves by the paper's deep Q-learner",
    "qlearning": "the paper's Q-learning baseline: a table over MADQRL's state sequence",
    "qlearning-compact": "Q-learning over the current reading (RSSI, SINR) only",
    "full-power": "no learner: A sends at full power, B stays",
    "random": "no learner: power and moves drawn at random",
    "oracle": "no learner: the best choice from the true channel (the headroom)",
}


@dataclass(frozen=True)
class Entry:
    """One line of the listing: a name (or several whole columns) and what it is, with
    an optional line beneath (an agent's tunable parameters)."""

    names: tuple[str, ...]
    text: str
    beneath: str = ""


def add_parser(commands: Any) -> None:
    lister = commands.add_parser(
        "list", help="list worlds, minds, layers, agents, learner kinds, arms and env ids"
    )
    lister.set_defaults(handler=list_everything)


def sections() -> list[tuple[str, list[Entry]]]:
    """The listing, section by section."""
    minds = [Entry((name,), " + ".join(build_mind(name).levels)) for name in LADDER]
    full = build_mind(LADDER[-1])
    agents: list[Entry] = []
    for level in LEVELS:
        if level not in full.levels:
            agents.append(Entry((level, "-", "-"), "not built yet"))
            continue
        for agent in full.layer(level):
            agents.append(
                Entry((level, agent.name, type(agent).__name__), agent.describe(), tunables(agent))
            )
    return [
        ("worlds (smca run WORLD)", [Entry((n,), t) for n, t in WORLDS.items()]),
        ("minds (--mind NAME; each holds every layer below it)", minds),
        ("layers and their agents, in priority order (mind configs name the class)", agents),
        ("learner kinds (learner = { kind = ... } in a mind config)", learner_entries()),
        ("arms of smca run link / field and experiment paper (--arm NAME)", arm_entries()),
        ("RL environments (pip install -e '.[rl]')", env_entries()),
    ]


def learner_entries() -> list[Entry]:
    from smca.learning.registry import learner_class, learner_kinds

    entries = []
    for kind in learner_kinds():
        if kind in LEARNERS:
            entries.append(Entry((kind,), LEARNERS[kind]))
            continue
        cls = learner_class(kind)  # registered: its module is already imported
        doc = (cls.__doc__ or "").strip().splitlines()
        about = f": {doc[0]}" if doc else ""
        entries.append(Entry((kind,), f"{cls.__name__} ({cls.__module__}, registered){about}"))
    entries.append(
        Entry(
            ("module:name",),
            "a learner of your own: the kind @smca.learning.register_learner('name') "
            "registers in module (imported from the working folder or an installed package)",
        )
    )
    return entries


def arm_entries() -> list[Entry]:
    return [Entry((arm,), ARM_TEXT.get(arm, "")) for arm in ARMS]


def env_entries() -> list[Entry]:
    from fungus_world.env_ids import ENV_IDS, PETTINGZOO_FACTORIES

    entries = [
        Entry((env_id,), f"Gymnasium: {entry.split(':')[1]} ({entry.split(':')[0]})")
        for env_id, entry in ENV_IDS.items()
    ]
    entries += [
        Entry((name,), f"PettingZoo: {text}") for name, text in PETTINGZOO_FACTORIES.items()
    ]
    return entries


def list_everything(args: argparse.Namespace, console: Console) -> int:
    show = folded if console.is_terminal else plain_text
    for title, entries in sections():
        show(console, title, entries)
    return 0


def tunables(agent: Agent) -> str:
    """``name=value`` of each parameter a higher layer may change at run time."""
    return ", ".join(f"{key}={value}" for key, value in agent.parameters().items())


def _widths(entries: Sequence[Entry]) -> list[int]:
    columns = max(len(e.names) for e in entries)
    return [max(len(e.names[i]) for e in entries if len(e.names) > i) for i in range(columns)]


def folded(console: Console, title: str, entries: Sequence[Entry]) -> None:
    """A terminal's listing: whole names in aligned columns, what each is wrapping beside
    them; where the names leave it under 30 columns, it folds onto the lines beneath."""
    console.print(Text(title, style="bold"))
    widths = _widths(entries)
    if console.width - (sum(widths) + 2 * len(widths)) - 2 < 30:
        _print_narrow(console, entries, widths)
    else:
        grid = Table.grid(padding=(0, 2), pad_edge=False)
        grid.add_column(width=0, no_wrap=True)  # the indent
        for index, width in enumerate(widths):
            style = "cyan" if index == len(widths) - 1 else "dim"
            grid.add_column(min_width=width, no_wrap=True, style=style)
        grid.add_column(overflow="fold", ratio=1)
        for entry in entries:
            names = [*entry.names, *[""] * (len(widths) - len(entry.names))]
            grid.add_row("", *names, entry.text)
            if entry.beneath:
                grid.add_row("", *[""] * len(widths), Text(f"tunable: {entry.beneath}", "green"))
        console.print(grid)
    console.print()


def _print_narrow(console: Console, entries: Sequence[Entry], widths: list[int]) -> None:
    """Names on their own line, what each is folded beneath under a hanging indent."""
    for entry in entries:
        line = Text("  ")
        for index, name in enumerate(entry.names):
            style = "cyan" if index == len(entry.names) - 1 else "dim"
            line.append(name.ljust(widths[index]) + "  ", style=style)
        line.rstrip()
        console.print(line, no_wrap=True, overflow="ignore", crop=False)
        console.print(Padding(Text(entry.text), (0, 0, 0, 6)))
        if entry.beneath:
            console.print(Padding(Text(f"tunable: {entry.beneath}", "green"), (0, 0, 0, 6)))


def plain_text(console: Console, title: str, entries: Sequence[Entry]) -> None:
    """Piped: every name whole in aligned columns, one entry a line, never wrapped."""
    widths = _widths(entries)
    lines = [title]
    for entry in entries:
        names = [*entry.names, *[""] * (len(widths) - len(entry.names))]
        cells = [name.ljust(width) for name, width in zip(names, widths, strict=True)]
        lines.append("  " + "  ".join([*cells, entry.text]).rstrip())
        if entry.beneath:
            lines.append("  " + " " * (sum(widths) + 2 * len(widths)) + f"tunable: {entry.beneath}")
    console.print("\n".join(lines) + "\n", markup=False, highlight=False, soft_wrap=True)
