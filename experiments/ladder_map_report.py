"""The ladder map's report: the Markdown tables, where each layer wins, and the heat map.

Only what survives Holm's correction over the map's family is bold or starred (the one
rule of :func:`smca_experiments.formatting.significant`; nothing in a quick map); every
caption names n, the interval (paired Student-t) and the correction. Minds of one's own
(``--mind-config``) get a section of their own, their tests outside the family.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from smca_experiments.formatting import (
    QUICK_NOTE,
    estimate,
    interval,
    number,
    p_value,
    significance_note,
    significant,
)
from smca_experiments.ladder import MEASURES

UPPER_LAYERS: tuple[str, ...] = (
    "reactive",
    "deliberative",
    "learning",
    "metacontrol",
    "metacognition",
)
"""The minds compared with the one below them, bottom up."""


def wins(summary: Mapping[str, Any], alpha: float = 0.05) -> dict[str, list[str]]:
    """Layer -> the primary conditions where it beats the mind below on some metric: marked
    significant by :func:`smca_experiments.formatting.significant` (Holm's p over the map's
    family below ``alpha``) with a positive difference; a duplicate of the default's test
    is no separate win, and a quick map, which makes no claim, wins nowhere."""
    quick = bool(summary.get("quick"))
    out: dict[str, list[str]] = {layer: [] for layer in UPPER_LAYERS}
    for condition in summary["conditions"]:
        if condition.get("robustness_of"):
            continue
        for layer, metrics in condition["comparisons"].items():
            if any(
                significant(c, quick=quick, alpha=alpha)
                and c["diff"] > 0
                and not c.get("duplicate_of_default")
                for c in metrics.values()
            ):
                out[layer].append(condition["name"])
    return out


def condition_label(condition: Mapping[str, Any]) -> str:
    """A condition's name, with "(default)" after it where it is the default world and
    its name does not say so already, and "(R: other)" where it is a robustness check of
    the condition named."""
    name = condition["name"]
    if condition["default"] and "default" not in name:
        name += " (default)"
    if condition.get("robustness_of"):
        name += f" (R: {condition['robustness_of']})"
    return name


def _cell(c: Mapping[str, Any], quick: bool) -> str:
    mark = "**" if significant(c, quick=quick) else ""
    same = " (= default)" if c.get("duplicate_of_default") else ""
    diff = f"{mark}{number(c['diff'], sign=True)}{mark}"
    if c.get("method") == "deterministic":
        return f"{diff} on every seed (deterministic, no test){same}"
    around = interval(c.get("low"), c.get("high"), sign=True)
    holm = f", p Holm {p_value(c['p_holm'])}" if "p_holm" in c else ""
    return f"{diff}{' ' + around if around else ''} p {p_value(c.get('p'))}{holm}{same}"


def markdown_report(summary: Mapping[str, Any]) -> str:
    """The map as Markdown: the paired gains per condition and layer, the own minds'
    gains, where each layer wins, the flags, then each condition's minds."""
    n = summary["seeds"]
    quick = bool(summary.get("quick"))
    families = summary["families"]
    lines = [
        "# SMCA ladder map",
        "",
        *([f"**{QUICK_NOTE[0].upper()}{QUICK_NOTE[1:]}.**", ""] if quick else []),
        f"Six cumulative minds in every condition of the declared grid ({summary['grid']}), "
        f"{n} seeds each (the same seeds for every mind and condition), up to "
        f"{summary['cycles']} cycles per life, {_lives(summary['train_episodes'])} before the "
        "measured one for the minds that learn. Every condition declared is reported.",
        "",
        "## Each layer against the mind below",
        "",
        f"Paired difference upper - lower over n = {n} seeds, with its 95% paired "
        "Student-t interval and the two-sided paired t-test's p (one method for both "
        "metrics), and Holm's adjusted p over the family: the primary conditions' "
        f"{families['primary']['tests']} distinct tests (life and efficiency), the "
        f"robustness checks' {families['robustness']['tests']} as a family of their own "
        "(the Benjamini-Hochberg q beside Holm's p in ladder_map.json). "
        + (
            significance_note(quick, marker="**bold**")
            if quick
            else "**Bold**: Holm's p < 0.05, and only that"
        )
        + ". '(= default)': both minds ran as in the default "
        "condition on every seed, so the test is the default's again (its Holm p shown). "
        "Condition marks: (R) a robustness check of the condition named, (!) a flag below.",
        "",
    ]
    for metric, unit in (("life_expectancy", "cycles"), ("efficiency", "")):
        label = metric.replace("_", " ") + (f" ({unit})" if unit else " (proportion)")
        lines += [f"### {label}", "", "| condition | " + " | ".join(UPPER_LAYERS) + " |"]
        lines.append("|---|" + "---|" * len(UPPER_LAYERS))
        for condition in summary["conditions"]:
            cells = [_cell(condition["comparisons"][u][metric], quick) for u in UPPER_LAYERS]
            lines.append(f"| {_label(condition)} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _own_minds_section(summary, quick)
    won = wins(summary)
    lines += ["## Where each layer wins", ""]
    for layer in UPPER_LAYERS:
        where = ", ".join(won[layer]) if won[layer] else "nowhere in this grid"
        if quick:
            where = "not said (a quick map makes no claim)"
        lines.append(
            f"- {layer} beats {layer_below(layer)} (Holm's p < 0.05 over the map's family, either "
            f"metric, primary conditions): {where}"
        )
    lines += ["", "## Flags", ""]
    flagged = [(c["name"], f) for c in summary["conditions"] for f in c.get("flags", [])]
    lines += [f"- {name}: {flag}" for name, flag in flagged] or ["- none"]
    counted = list(summary["conditions"][0].get("runs_equal_to_default", {}))
    lines += [
        "",
        f"Runs equal to the same mind's run in the default condition, of n = {n} seeds:",
        "",
        "| condition | " + " | ".join(counted) + " |",
        "|---|" + "---|" * len(counted),
    ]
    for condition in summary["conditions"]:
        counts = condition.get("runs_equal_to_default", {})
        cells = [str(counts.get(m, 0)) for m in counted]
        lines.append(f"| {_label(condition)} | " + " | ".join(cells) + " |")
    lines += ["", "## The conditions", ""]
    for condition in summary["conditions"]:
        lines += [
            f"### {condition_label(condition)}",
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


def _own_minds_section(summary: Mapping[str, Any], quick: bool) -> list[str]:
    """Each mind of one's own against the standard mind of its top layer, per condition
    (outside the map's family: the p is not corrected)."""
    own = summary.get("own_minds") or {}
    if not own:
        return []
    lines = [
        "## Your minds against the standard mind of their top layer",
        "",
        f"Paired difference own - standard over the same n = {summary['seeds']} seeds, 95% "
        "paired Student-t interval and the paired t-test's p, as above; these tests are not "
        "in the map's family, so " + significance_note(quick, marker="**bold**") + ".",
        "",
    ]
    for label, about in own.items():
        lines += [
            f"### {label} - {about['against']} (from `{about['source']}`)",
            "",
            "| condition | life expectancy (cycles) | efficiency |",
            "|---|---|---|",
        ]
        for condition in summary["conditions"]:
            found = condition.get("own_comparisons", {}).get(label)
            if found is None:
                continue
            cells = [_cell(found[m], quick) for m in ("life_expectancy", "efficiency")]
            lines.append(f"| {_label(condition)} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def _label(condition: Mapping[str, Any]) -> str:
    """A condition's label in the tables, with (!) where it carries a flag."""
    return condition_label(condition) + (" (!)" if condition.get("flags") else "")


def _lives(count: int) -> str:
    return f"{count} training {'life' if count == 1 else 'lives'}"


def layer_below(layer: str) -> str:
    """The standard mind one layer below ``layer``'s, which the map pairs it with."""
    from smca.minds import LADDER

    return LADDER[LADDER.index(layer) - 1]


def _interval(value: Mapping[str, float]) -> str:
    return estimate(value)
