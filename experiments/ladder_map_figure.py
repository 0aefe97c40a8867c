"""The ladder map's figure: one heat map per metric, rows the layers (each paired against
the mind below), columns the conditions, each cell the mean paired gain.

Minds of one's own (``--mind-config``) get a row each, against the standard mind of
their top layer. The colour is a diverging scale centred at 0 and scaled per row (each row's largest
|gain| is its darkest cell; the row's scale is written at its right), so the upper
layers' gains read as clearly as the reactive layer's large one. The number in each cell
is the gain itself; a star marks what :func:`smca_experiments.formatting.significant`
marks: Holm's p over the map's family below 0.05 (nothing in a quick map). The caption
gives n, the interval and the correction.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from smca_experiments.formatting import QUICK_NOTE, number, significance_note, significant

from smca.files import atomic_write

METRICS: tuple[tuple[str, str], ...] = (
    ("life_expectancy", "life expectancy gain (cycles)"),
    ("efficiency", "efficiency gain (collected / available)"),
)


def heat_map(path: Path, summary: Mapping[str, Any]) -> Path:
    """Write the map of ``summary`` (``ladder_map.json``'s content) to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from smca_experiments.ladder_map_report import UPPER_LAYERS, condition_label, layer_below

    conditions = summary["conditions"]
    quick = bool(summary.get("quick"))
    own = summary.get("own_minds") or {}
    rows = [f"{layer} - {layer_below(layer)}" for layer in UPPER_LAYERS]
    rows += [f"{label} - {about['against']}" for label, about in own.items()]
    columns = [condition_label(c) for c in conditions]
    width = max(7.0, 2.6 + 0.95 * len(columns))
    fig, axes = plt.subplots(
        len(METRICS),
        1,
        figsize=(width, 1.2 + (0.41 * len(rows) + 0.5) * len(METRICS) + 0.9),
        squeeze=False,
        constrained_layout=True,
    )
    for ax, (metric, title) in zip(axes[:, 0], METRICS, strict=True):
        cells = [[c["comparisons"][u][metric] for c in conditions] for u in UPPER_LAYERS]
        cells += [[c["own_comparisons"][label][metric] for c in conditions] for label in own]
        gain = np.array([[cell["diff"] for cell in row] for row in cells], dtype=float)
        largest = np.nanmax(np.abs(gain), axis=1, keepdims=True)
        scale = np.where(largest > 0, largest, 1.0)
        ax.imshow(gain / scale, cmap="RdBu", vmin=-1.0, vmax=1.0, aspect="auto")
        for i, row in enumerate(cells):
            for j, cell in enumerate(row):
                shade = abs(gain[i, j] / scale[i, 0])
                star = "*" if significant(cell, quick=quick) else ""
                ax.text(
                    j,
                    i,
                    number(gain[i, j], sign=True) + star,
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="white" if shade > 0.6 else "black",
                )
        ax.set_xticks(range(len(columns)), columns, rotation=30, ha="right", fontsize=8)
        ax.set_yticks(range(len(rows)), rows, fontsize=8)
        ax.set_xticks(np.arange(-0.5, len(columns)), minor=True)
        ax.set_yticks(np.arange(-0.5, len(rows)), minor=True)
        ax.grid(which="minor", color="white", linewidth=1.5)
        ax.tick_params(which="minor", length=0)
        ax.set_title(title, fontsize=10, loc="left")
        twin = ax.secondary_yaxis("right")
        twin.set_yticks(range(len(rows)), [f"±{number(s)}" for s in largest[:, 0]], fontsize=7)
        twin.set_ylabel("colour scale of the row", fontsize=7)
    heading = "Paired gain of each SMCA layer over the mind below, per world condition"
    if quick:
        heading = f"QUICK RUN, NO CLAIM. {heading}"
    fig.suptitle(heading, fontsize=11, color="#B00000" if quick else "black", wrap=True)
    families = summary.get("families", {})
    corrected = bool(families)
    if quick:
        marks = significance_note(quick)
    elif corrected:
        marks = (
            "* Holm-adjusted p < 0.05 over the map's family (the primary conditions' "
            f"{families['primary']['tests']} distinct tests; the robustness checks (R) "
            f"{families['robustness']['tests']} as a family of their own; BH q in "
            "ladder_map.json)"
        )
    else:
        marks = significance_note(quick)
    if own and not quick:
        marks += "; own minds' rows: * p < 0.05, outside the family, uncorrected"
    caption = (
        f"Mean paired difference (upper - lower mind) over n = {summary['seeds']} seeds, the "
        "same seeds for every mind and condition; 95% paired Student-t intervals and the "
        "two-sided paired t-test (one method for both metrics) in ladder_map.md. Colour: red "
        "worse, blue better, scaled per row (scale at the right). " + marks + "."
    )
    if quick:
        caption = f"{QUICK_NOTE[0].upper()}{QUICK_NOTE[1:]}. " + caption
    fig.text(0.01, 0.01, caption, fontsize=7.5, wrap=True, ha="left", va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.08, 1, 0.92))
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return path
