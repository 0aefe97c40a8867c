"""Summary tables of ``smca run``: one row per metric, named as its JSON key reads, with
its unit in a column of its own, and counts shown as whole numbers."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from rich.table import Table
from rich.text import Text

UNIT_WORDS = {
    "j": "J",
    "bits": "bit",
    "bytes": "B",
    "s": "s",
    "seconds": "s",
    "db": "dB",
    "dbm": "dBm",
}
"""A last word of a metric's key that is its unit (``energy_j``: energy in J)."""

SYMBOLS = frozenset({"j", "s", "db", "dbm"})
"""Unit words that are symbols: the label drops them (``energy``, unit ``J``); the others
stay in the label (``delivered bits``, unit ``bit``)."""

UNITS = {
    "robots": "robots",
    "cycles": "cycles",
    "alive": "robots",
    "deaths": "deaths",
    "life_expectancy_mean": "cycles",
    "life_expectancy_std": "cycles",
    "energy_final_mean": "energy",
    "energy_mean": "energy",
    "score_mean": "points",
    "score_total": "points",
    "collected_value": "points",
    "available_value": "points",
    "efficiency": "collected / available",
    "decision_cost_mean": "energy",
    "moves_mean": "moves",
    "failed_moves_mean": "moves",
    "cycles_diseased_mean": "cycles",
    "bits_per_joule": "bit/J",
    "radio_bits_per_joule": "bit/J",
    "success_rate": "share",
    "pipeline_completion": "share of tasks",
    "mean_power_level": "level",
    "move_rate": "share of slots",
    "slots": "slots",
    "slots_per_iteration": "slots",
    "iterations": "iterations",
    "moves": "moves",
    "retries": "retries",
    "stranded_robot_slots": "robot-slots",
    "workable_cells": "cells",
    "cells_finished": "cells",
    "learner_choices": "choices",
}
"""Units of the metrics whose key does not end in one."""

PREFIX_UNITS = {
    "eaten_": "items",
    "collected_": "items",
    "cells_completed.": "cells",
    "messages_": "messages",
    "transmissions_": "transmissions",
}

LABELS = {"wall_seconds": "wall time"}

WHOLE_UNITS = frozenset({"bit", "B", "robots", "deaths", "slots", "cells", "messages"})
"""Units that count things: a value in them is shown as a whole number."""


def label_and_unit(key: str) -> tuple[str, str]:
    """How the table names the metric ``key``, and its unit ("" for a pure number)."""
    words = key.split("_")
    if key in UNITS:
        unit = UNITS[key]
    elif words[-1].lower() in UNIT_WORDS and len(words) > 1:
        unit = UNIT_WORDS[words[-1].lower()]
        if words[-1].lower() in SYMBOLS:
            words.pop()
    elif len(words) > 2 and words[-2].lower() in UNIT_WORDS and len(words[-1]) == 1:
        unit = UNIT_WORDS[words[-2].lower()]  # learner_memory_bytes_a: of robot A
        if words[-2].lower() in SYMBOLS:
            words.pop(-2)
    else:
        unit = next((u for p, u in PREFIX_UNITS.items() if key.startswith(p)), "")
    label = LABELS.get(key, " ".join(words).replace(".", ": "))
    return label, unit


def shown(value: Any, unit: str) -> str:
    """A value as the table prints it: counts whole, fractions to three decimals."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, int) or unit in WHOLE_UNITS or float(value).is_integer():
        return f"{round(value):,}"
    return f"{value:,.3f}"


def summary_table(title: str, summary: Mapping[str, Any]) -> Table:
    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in summary.items():
        label, unit = label_and_unit(key)
        table.add_row(Text(label), Text(shown(value, unit)), Text(unit))
    return table
