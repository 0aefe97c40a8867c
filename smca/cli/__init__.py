"""The ``smca`` command: the application shell that composes minds, worlds and experiments.

This package is the one part of ``smca`` that imports ``fungus_world`` and ``experiments``.
Each command is one module holding its parser function beside its handler; this module
puts them together. Every bad input ends in one line on stderr and exit status 2, never a
traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
from collections.abc import Sequence

from smca.cli import (
    classic,
    confirm,
    docs,
    field,
    graph,
    ladder,
    ladder_map,
    link,
    listing,
    paper,
)
from smca.cli.shell import (
    EXIT_BAD_INPUT,
    EXIT_CLOSED_PIPE,
    GuardedStdout,
    InputError,
    Parser,
    ShellConsole,
)
from smca.core import SmcaError
from smca.core.errors import printable
from smca.limits import current_limits


def _output_refused(error: OSError) -> int:
    reason = error.strerror or type(error).__name__
    print(f"smca: error: standard output could not be written: {reason}", file=sys.stderr)
    return EXIT_BAD_INPUT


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
    confirm.add_parser(experiments)

    graph.add_parser(commands)
    listing.add_parser(commands)
    docs.add_parser(commands)
    add_debug_option(parser)
    return parser


def add_debug_option(parser: argparse.ArgumentParser) -> None:
    """Give every command (each leaf of the parser tree) ``--debug``."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for command in dict.fromkeys(action.choices.values()):
                add_debug_option(command)
            return
    parser.add_argument(
        "--debug",
        action="store_true",
        help="on an error, show the full traceback (of your own agent's code, say)",
    )


def bad_input(error: BaseException) -> bool:
    """Whether ``error`` is about the input (config, flags, files, a user's agent), which
    the shell reports in one line, rather than a fault of smca."""
    if isinstance(error, SmcaError | InputError | ImportError):
        return True
    if isinstance(error, MemoryError):  # an allocation a config asked for, refused at once
        return True
    if isinstance(error, ValueError):
        from fungus_world.errors import ConfigError

        return isinstance(error, ConfigError)
    return False


def one_line(error: BaseException) -> str:
    """The error as one printable line (names from files escaped, never raw controls)."""
    text = " ".join(printable(str(error)).split())
    if isinstance(error, MemoryError):
        return f"not enough memory for what the input asks ({text or 'MemoryError'})"
    return text


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    console = ShellConsole()
    stdout = sys.stdout = GuardedStdout(sys.stdout)
    try:
        current_limits()  # a bad SMCA_LIMITS is refused before any work
        status = args.handler(args, console)
        stdout.flush()
        if stdout.failure is not None:
            return _output_refused(stdout.failure)
        return status
    except KeyboardInterrupt:
        print("smca: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return closed_pipe()
    except Exception as error:
        if bad_input(error):
            stdout.flush()  # a summary printed before the error goes out first
            if args.debug:
                traceback.print_exception(error)
            hint = " (--debug shows the traceback)" if error.__cause__ and not args.debug else ""
            print(f"smca: error: {one_line(error)}{hint}", file=sys.stderr)
            return EXIT_BAD_INPUT
        from smca_experiments.runner import SweepError

        if not isinstance(error, SweepError):
            raise
        if args.debug:
            traceback.print_exception(error)
        print(f"smca: {one_line(error)}", file=sys.stderr)
        return 1
    finally:
        sys.stdout = stdout.stream


def closed_pipe() -> int:
    """The reader of stdout went away (``smca list | head -1``): stop quietly, as a
    command ended by SIGPIPE does, and keep the interpreter from complaining on exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return EXIT_CLOSED_PIPE
