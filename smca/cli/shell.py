"""What every ``smca`` command shares: the parser class, argument types and the refusal
error."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from rich.console import Console

from smca.core.tunable import SEED_MAX
from smca.files import OutputError

WORLDS = {
    "classic": "the classic Fungus World: fungus, ores, medicine and blocks on a grid",
    "link": "the paper's robots A and B: A picks transmit power, B moves for a better link",
    "field": "the agriculture field: task robots plough, level, manure, sow over the radio",
}

FILE_METAVARS = frozenset({"FILE", "DIR"})
"""Metavars of options that name a file or folder (see :meth:`Parser.add_argument`)."""

EXIT_BAD_INPUT = 2
EXIT_CLOSED_PIPE = 141
"""128 + SIGPIPE: what a shell reports for a command whose reader closed the pipe."""


class ShellConsole(Console):
    """rich's console, but a closed stdout raises :class:`BrokenPipeError` for the shell
    to end quietly with its own exit status (rich's own exits with status 1)."""

    def on_broken_pipe(self) -> None:
        self.quiet = True
        raise BrokenPipeError


class InputError(Exception):
    """A command-line input the shell refuses, with the one line that says why."""


class DefaultsShown(argparse.HelpFormatter):
    """Help that ends each option with its default, unless the help already says it or
    there is none to say (a flag, an unset option)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or default is argparse.SUPPRESS
            or isinstance(default, bool)
            or not action.option_strings
        ):
            return action.help
        return f"{text} (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """argparse with defaults in the help, one-line errors (no usage dump) and exit
    status 2."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", DefaultsShown)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        """As argparse's, but an option whose metavar is ``FILE`` or ``DIR`` refuses an empty
        name (``--json ''``), so no file option can be switched off by accident."""
        if kwargs.get("metavar") in FILE_METAVARS and "type" not in kwargs:
            kwargs["type"] = file_name
        return super().add_argument(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {value}")
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be at least 1, got 0")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {text}")
    return value


def file_name(text: str) -> str:
    """A file or folder name: not empty (``--json ''`` is a mistake, never "no file")."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a file name, got an empty one")
    return text


def seed(text: str) -> int:
    """A seed: a whole number from 0 to 2**63 - 1 (what numpy and torch both take)."""
    value = non_negative_int(text)
    if value > SEED_MAX:
        raise argparse.ArgumentTypeError(f"must be at most 2**63 - 1, got {value}")
    return value


def save_all(writes: Sequence[tuple[str, Callable[[], None]]]) -> None:
    """Run every write of a finished run (its summary already printed), then raise one
    :class:`OutputError` naming each file that could not be written, if any."""
    failed = []
    for _, write in writes:
        try:
            write()
        except OutputError as error:
            failed.append(" ".join(str(error).split()))
    if failed:
        raise OutputError("; ".join(failed) + " (the run finished; its summary is above)")


class GuardedStdout:
    """Standard output that survives a full disk (``> /dev/full``): the first failed
    write is kept in :attr:`failure`, the rest of the output goes to /dev/null, and the
    command carries on (its files still get written) and reports it at the end. A closed
    pipe (EPIPE) is left to propagate."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.failure: OSError | None = None

    def _failed(self, error: OSError) -> None:
        if isinstance(error, BrokenPipeError):
            raise error
        if self.failure is None:
            self.failure = error
            try:
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, self.stream.fileno())
                os.close(devnull)
            except (OSError, ValueError):
                pass

    def write(self, text: str) -> int:
        if self.failure is None:
            try:
                return self.stream.write(text)
            except OSError as error:
                self._failed(error)
        return len(text)

    def flush(self) -> None:
        if self.failure is None:
            try:
                self.stream.flush()
            except OSError as error:
                self._failed(error)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.stream, name)
