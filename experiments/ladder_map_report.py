"""The ladder map's report: the Markdown tables, where each layer wins, and the heat map.

Only what survives Holm's correction over the map's family is bold or starred; every
caption names n, the interval (paired Student-t) and the correction.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from smca_experiments.ladder import MEASURES

UPPER_LAYERS: tuple[str, ...] = (
    "reactive",
    "deliberative",
    "learning",
    "metacontrol",
    "metacognition",
)
"""The minds compared with the one below them, bottom up."""


def wins(summary: Mapping[str, Any]) -> dict[str, list[str]]:
    """Layer -> the primary conditions where it beats the mind below on some metric with
    Holm's p (over the map's family) below alpha and a positive difference; a duplicate
    of the default's test is no separate win."""
    out: dict[str, list[str]] = {layer: [] for layer in UPPER_LAYERS}
    for condition in summary["conditions"]:
        if condition.get("robustness_of"):
            continue
        for layer, metrics in condition["comparisons"].items():
            if any(
                c["survives"] and c["diff"] > 0 and not c["duplicate_of_default"]
                for c in metrics.values()
            ):
                out[layer].append(condition["name"])
    return out


def _cell(c: Mapping[str, Any], digits: int) -> str:
    mark = "**" if c["survives"] else ""
    same = " (= default)" if c["duplicate_of_default"] else ""
    diff = f"{mark}{c['diff']:+.{digits}f}{mark}"
    if c.get("method") == "deterministic":
        return f"{diff} on every seed (deterministic, no test){same}"
    low, high = (_shown(c[k], f"+.{digits}f") for k in ("low", "high"))
    p, holm = _shown(c["p"], ".2g"), _shown(c["p_holm"], ".2g")
    return f"{diff} [{low}, {high}] p={p}, p_Holm={holm}{same}"


def _shown(value: float | None, spec: str) -> str:
    """A number, or n/a where there is none (fewer than 2 seeds, no test)."""
    if value is None or value != value:
        return "n/a"
    return format(value, spec)


def markdown_report(summary: Mapping[str, Any]) -> str:
    """The map as Markdown: the paired gains per condition and layer, then each
    condition's six minds."""
    n = summary["seeds"]
    lines = [
        "# SMCA ladder map",
        "",
        f"Six cumulative minds in every condition of the declared grid ({summary['grid']}), "
        f"{n} seeds each (the same seeds for every mind and condition), up to "
        f"{summary['cycles']} cycles per life, {_lives(summary['train_episodes'])} before the "
        "measured one for the minds that learn. Every condition declared is reported.",
        "",
        "## Each layer against the mind below",
        "",
        f"Paired difference upper - lower over n = {n} seeds, with its 95% paired "
        "Student-t interval and the two-sided paired t-test's p (one method for both), and "
        "Holm's adjusted p over the family: the primary conditions' "
        f"{summary['families']['primary']['tests']} distinct tests (life and efficiency), "
        "the robustness checks' "
        f"{summary['families']['robustness']['tests']} as a family of their own. **Bold**: "
        "Holm's p < 0.05, and only that. '(= default)': both minds ran as in the default "
        "condition on every seed, so the test is the default's again (its Holm p shown). "
        "Condition marks: (R) a robustness check of the condition named, (!) a flag below.",
        "",
    ]
    for metric, digits, unit in (("life_expectancy", 1, "cycles"), ("efficiency", 3, "")):
        label = metric.replace("_", " ") + (f" ({unit})" if unit else " (proportion)")
        lines += [f"### {label}", "", "| condition | " + " | ".join(UPPER_LAYERS) + " |"]
        lines.append("|---|" + "---|" * len(UPPER_LAYERS))
        for condition in summary["conditions"]:
            name = _label(condition)
            cells = [_cell(condition["comparisons"][u][metric], digits) for u in UPPER_LAYERS]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append("")
    won = wins(summary)
    lines += ["## Where each layer wins", ""]
    for layer in UPPER_LAYERS:
        where = ", ".join(won[layer]) if won[layer] else "nowhere in this grid"
        lines.append(
            f"- {layer} beats {_below(layer)} (Holm's p < 0.05 over the map's family, either "
            f"metric, primary conditions): {where}"
        )
    lines += ["", "## Flags", ""]
    flagged = [(c["name"], f) for c in summary["conditions"] for f in c.get("flags", [])]
    lines += [f"- {name}: {flag}" for name, flag in flagged] or ["- none"]
    lines += [
        "",
        f"Runs equal to the same mind's run in the default condition, of n = {n} seeds:",
        "",
        "| condition | " + " | ".join(summary["conditions"][0]["minds"]) + " |",
        "|---|" + "---|" * len(summary["conditions"][0]["minds"]),
    ]
    for condition in summary["conditions"]:
        counts = condition.get("runs_equal_to_default", {})
        cells = [str(counts.get(m, 0)) for m in condition["minds"]]
        lines.append(f"| {_label(condition)} | " + " | ".join(cells) + " |")
    lines += ["", "## The conditions", ""]
    for condition in summary["conditions"]:
        lines += [
            f"### {condition['name']}" + (" (default)" if condition["default"] else ""),
            "",
            condition["description"] or "",
            "",
            (f"World fields: `{condition['world']}`" if condition["world"] else "The default world")
            + (
                f"; decision costs: `{condition['decision_costs']}`"
                if condition["decision_costs"]
                else ""
            )
            + (
                "; learners keep exploring in the measured life"
                if condition.get("explore_when_measured")
                else ""
            ),
            "",
            f"Mean [95% interval] over n = {n} seeds (life, resources, decision cost: "
            "Student-t; efficiency: percentile bootstrap).",
            "",
            "| mind | " + " | ".join(m.column for m in MEASURES) + " |",
            "|---|" + "---|" * len(MEASURES),
        ]
        for mind, values in condition["minds"].items():
            cells = [_interval(values[m.key]) for m in MEASURES]
            lines.append(f"| {mind} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _label(condition: Mapping[str, Any]) -> str:
    name = condition["name"] + (" (default)" if condition["default"] else "")
    if condition.get("robustness_of"):
        name += f" (R: {condition['robustness_of']})"
    if condition.get("flags"):
        name += " (!)"
    return name


def _lives(count: int) -> str:
    return f"{count} training {'life' if count == 1 else 'lives'}"


def _below(layer: str) -> str:
    from smca.minds import LADDER

    return LADDER[LADDER.index(layer) - 1]


def _interval(value: Mapping[str, float]) -> str:
    return f"{value['mean']:.3g} [{value['low']:.3g}, {value['high']:.3g}]"


def heat_map(path: Path, summary: Mapping[str, Any]) -> Path:
    """Two panels (life, efficiency): rows the layers, columns the conditions, colour
    the paired gain over the mind below; a dot marks p < 0.05."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    conditions = summary["conditions"]
    names = [c["name"] + (" (default)" if c["default"] else "") for c in conditions]
    fig, axes = plt.subplots(
        1, 2, figsize=(2.0 + 1.3 * len(conditions) * 2, 4.2), squeeze=False, constrained_layout=True
    )
    for ax, (metric, digits) in zip(
        axes[0], (("life_expectancy", 1), ("efficiency", 2)), strict=True
    ):
        gain = np.array(
            [[c["comparisons"][u][metric]["diff"] for c in conditions] for u in UPPER_LAYERS]
        )
        kept = np.array(
            [[c["comparisons"][u][metric]["survives"] for c in conditions] for u in UPPER_LAYERS]
        )
        top = float(np.abs(gain).max()) or 1.0
        image = ax.imshow(gain, cmap="RdBu", vmin=-top, vmax=top, aspect="auto")
        for i in range(gain.shape[0]):
            for j in range(gain.shape[1]):
                star = " *" if kept[i, j] else ""
                ax.text(
                    j, i, f"{gain[i, j]:+.{digits}f}{star}", ha="center", va="center", fontsize=7
                )
        ax.set_xticks(range(len(names)), names, rotation=35, ha="right", fontsize=8)
        ax.set_yticks(
            range(len(UPPER_LAYERS)), [f"{u} - {_below(u)}" for u in UPPER_LAYERS], fontsize=8
        )
        unit = "cycles" if metric == "life_expectancy" else "proportion"
        ax.set_title(f"{metric.replace('_', ' ')} gain ({unit})", fontsize=10)
        fig.colorbar(image, ax=ax, shrink=0.8)
    fig.suptitle(
        f"Paired gain of each layer over the mind below, mean over n = {summary['seeds']} seeds "
        "(* Holm-adjusted paired t-test p < 0.05 over the map's family; 95% paired Student-t "
        "intervals in ladder_map.md)",
        fontsize=10,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
