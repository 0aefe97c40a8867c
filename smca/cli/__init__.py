"""The ``smca`` command: the application shell that composes minds, worlds and experiments.

This package is the one part of ``smca`` that imports ``fungus_world`` and ``experiments``.
Each command is one module holding its parser function beside its handler; this module
puts them together. Every bad input ends in one line on stderr and exit status 2, never a
traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from rich.console import Console

from fungus_world.errors import ConfigError
from smca.cli import classic, field, graph, ladder, ladder_map, link, listing, paper
from smca.cli.shell import EXIT_BAD_INPUT, InputError, Parser
from smca.core import SmcaError


def build_parser() -> Parser:
    parser = Parser(
        prog="smca",
        description="Society of Mind Cognitive Architecture: run minds in Fungus World.",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    commands.required = True

    run = commands.add_parser("run", help="run a world with a mind")
    worlds = run.add_subparsers(dest="world", metavar="WORLD", parser_class=Parser)
    worlds.required = True
    classic.add_parser(worlds)
    link.add_parser(worlds)
    field.add_parser(worlds)

    experiment = commands.add_parser("experiment", help="run a reproducible sweep of seeds")
    experiments = experiment.add_subparsers(
        dest="experiment", metavar="EXPERIMENT", parser_class=Parser
    )
    experiments.required = True
    ladder.add_parser(experiments)
    ladder_map.add_parser(experiments)
    paper.add_parser(experiments)

    graph.add_parser(commands)
    listing.add_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    console = Console()
    try:
        return args.handler(args, console)
    except (ConfigError, SmcaError, InputError, ImportError) as error:
        console.file.flush()
        print(f"smca: error: {' '.join(str(error).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RuntimeError as error:
        if type(error).__name__ != "SweepError":
            raise
        print(f"smca: {' '.join(str(error).split())}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("smca: interrupted", file=sys.stderr)
        return 130
