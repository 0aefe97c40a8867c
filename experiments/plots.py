"""PNG figures of sweep summaries: bars with 95% error bars (matplotlib, no display)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from smca_experiments.report import Measure

from smca.files import atomic_write


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _errors(values: Sequence[Mapping[str, float]]) -> list[list[float]]:
    low = [0.0 if math.isnan(v["low"]) else v["mean"] - v["low"] for v in values]
    high = [0.0 if math.isnan(v["high"]) else v["high"] - v["mean"] for v in values]
    return [low, high]


def grouped_bars(
    path: Path,
    summary: Mapping[str, Mapping[str, Mapping[str, float]]],
    measures: Sequence[Measure],
    *,
    title: str,
    caption: str = "",
) -> Path:
    """One panel per measure (two a row), one bar per group, with its 95% interval;
    ``caption`` (n, interval type, correction) under the panels."""
    plt = _pyplot()
    groups = list(summary)
    columns = min(2, len(measures))
    rows = -(-len(measures) // columns)
    fig, axes = plt.subplots(
        rows, columns, figsize=(5.0 * columns, 3.4 * rows + 0.8), squeeze=False
    )
    for ax in axes.flat[len(measures) :]:
        ax.axis("off")
    for ax, measure in zip(axes.flat, measures, strict=False):
        values = [summary[g][measure.key] for g in groups]
        ax.bar(
            groups,
            [v["mean"] for v in values],
            yerr=_errors(values),
            capsize=4,
            color="#4C72B0",
            edgecolor="black",
            linewidth=0.5,
        )
        ax.set_title(measure.label, fontsize=10)
        ax.tick_params(axis="x", labelrotation=45, labelsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title, fontsize=11, wrap=True)
    if caption:
        fig.text(0.01, 0.01, caption, fontsize=8, wrap=True, va="bottom")
    fig.tight_layout(rect=(0, 0.07 if caption else 0, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return path


def bars_by_iteration(
    path: Path,
    series: Mapping[str, Mapping[int, Mapping[str, float]]],
    *,
    title: str,
    ylabel: str,
) -> Path:
    """Grouped bars: x = iteration, one bar per series (learner), with 95% intervals."""
    plt = _pyplot()
    names = list(series)
    iterations = sorted({i for s in series.values() for i in s})
    width = 0.8 / max(len(names), 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colours = ["#4C72B0", "#DD8452", "#55A868", "#C44E52"]
    for k, name in enumerate(names):
        values = [series[name][i] for i in iterations]
        xs = [j + (k - (len(names) - 1) / 2) * width for j in range(len(iterations))]
        ax.bar(
            xs,
            [v["mean"] for v in values],
            width=width,
            yerr=_errors(values),
            capsize=4,
            label=name,
            color=colours[k % len(colours)],
            edgecolor="black",
            linewidth=0.5,
        )
    ax.set_xticks(range(len(iterations)), [str(i) for i in iterations])
    ax.set_xlabel("iterations")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=120))
    plt.close(fig)
    return path
