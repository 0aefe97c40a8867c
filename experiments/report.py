"""Summaries of a sweep: mean and 95% interval per group, as JSON, CSV and rich tables."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.stats import mean_ci

from smca.files import atomic_write_text  # the one atomic writer, also used from here


@dataclass(frozen=True)
class Measure:
    """A result field to summarise, how tables and plots label it, and the interval that
    fits it: ``"t"`` (Student-t) or ``"proportion"`` (percentile bootstrap, inside [0, 1])."""

    key: str
    label: str
    short: str = ""
    interval: str = "t"

    @property
    def column(self) -> str:
        """The header a table uses (the short name, else the label)."""
        return self.short or self.label


def summarise(
    groups: Mapping[str, Sequence[Mapping[str, Any]]], measures: Sequence[Measure]
) -> dict[str, dict[str, dict[str, float]]]:
    """group -> measure -> {mean, low, high, n} over that group's results."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for group, results in groups.items():
        out[group] = {}
        for measure in measures:
            values = [float(r[measure.key]) for r in results]
            if measure.interval == "proportion":
                from smca_experiments.paired import proportion_interval

                out[group][measure.key] = proportion_interval(values)
                continue
            interval = mean_ci(values)
            out[group][measure.key] = {
                "mean": interval.mean,
                "low": interval.low,
                "high": interval.high,
                "n": interval.n,
            }
    return out


def strict_json(value: Any) -> Any:
    """``value`` with NaN and infinities as null and numpy numbers as Python's, so that
    it dumps as strict JSON (which has no NaN or Infinity)."""
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer | np.bool_):
        return value.item()
    if isinstance(value, np.ndarray):
        return strict_json(value.tolist())
    if isinstance(value, dict):
        return {str(k): strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict_json(v) for v in value]
    return value


def write_json(path: Path, payload: Any) -> None:
    """``payload`` as strict JSON (NaN and infinities as null), atomically."""
    text = json.dumps(strict_json(payload), indent=2, default=float, allow_nan=False)
    atomic_write_text(path, text + "\n")


def write_csv(
    path: Path,
    group_name: str,
    summary: Mapping[str, Mapping[str, Mapping[str, float]]],
    measures: Sequence[Measure],
) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    header = [group_name]
    for m in measures:
        header += [f"{m.key}_mean", f"{m.key}_low", f"{m.key}_high"]
    writer.writerow([*header, "n"])
    for group, values in summary.items():
        row: list[Any] = [group]
        for m in measures:
            v = values[m.key]
            row += [v["mean"], v["low"], v["high"]]
        writer.writerow([*row, next(iter(values.values()))["n"]])
    atomic_write_text(path, buffer.getvalue())


def format_interval(value: Mapping[str, float]) -> str:
    """``mean [low, high]`` (just the mean when the interval is undefined), in the one
    format of :mod:`smca_experiments.formatting`."""
    from smca_experiments.formatting import estimate

    return estimate(value)


def summary_table(
    title: str,
    group_name: str,
    summary: Mapping[str, Mapping[str, Mapping[str, float]]],
    measures: Sequence[Measure],
    caption: str = "",
):
    """A rich table: one row per group, one column per measure, each cell the mean over
    its 95% interval (two lines, so 80 columns hold the table without splitting either)."""
    from smca_experiments.formatting import (
        interval,
        name_column,
        number,
        number_column,
        stacked,
        table,
    )

    out = table(title, caption)
    name_column(out, group_name)
    for m in measures:
        number_column(out, m.column)
    for group, values in summary.items():
        cells = [
            stacked(
                number(values[m.key]["mean"]), interval(values[m.key]["low"], values[m.key]["high"])
            )
            for m in measures
        ]
        out.add_row(group, *cells)
    return out
