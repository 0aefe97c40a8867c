"""Summary tables of ``smca run``: one row per metric, named as its JSON key reads, with
its unit in a column of its own, and counts shown as whole numbers."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from rich.table import Table  # noqa: F401  (the type of a summary table)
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
    "radio_energy_efficiency": "bit/J",
    "energy_efficiency": "bit/J",
    "delivery_ratio": "delivered / created",
    "attempts": "transmissions",
    "link_moves": "moves",
    "learners_never_acting": "learners",
    "mean_interferer_level": "level",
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
    """A value as the table prints it, in the reports' one format
    (:func:`smca_experiments.formatting.number`): counts whole, ``None`` as ``none``."""
    from smca_experiments.formatting import number

    if value is None:
        return "none"
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if unit in WHOLE_UNITS and math.isfinite(value):
        value = round(value)
    return number(value)


def summary_table(title: str, summary: Mapping[str, Any]) -> Table:
    from rich import box
    from smca_experiments.formatting import number_column, table

    table = table(title, box=box.HEAVY_HEAD, collapse_padding=False, pad_edge=True)
    table.add_column("metric")
    number_column(table, "value")
    table.add_column("unit")
    for key, value in summary.items():
        label, unit = label_and_unit(key)
        table.add_row(Text(label), Text(shown(value, unit)), Text(unit))
    return table
