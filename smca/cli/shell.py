"""What every ``smca`` command shares: the parser class, argument types, the refusal
error and the summary table."""

from __future__ import annotations

import argparse
from typing import Any, NoReturn

from rich.table import Table

WORLDS = {
    "classic": "the classic Fungus World: fungus, ores, medicine and blocks on a grid",
    "link": "the paper's robots A and B: A picks transmit power, B moves for a better link",
    "field": "the agriculture field: task robots plough, level, manure, sow over the radio",
}

EXIT_BAD_INPUT = 2


class InputError(Exception):
    """A command-line input the shell refuses, with the one line that says why."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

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


def summary_table(title: str, summary: dict[str, Any]) -> Table:
    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, value in summary.items():
        text = f"{value:.3f}" if isinstance(value, float) and not value.is_integer() else str(value)
        table.add_row(key.replace("_", " "), text)
    return table
