"""``confirmation.md``: the verdict of every registered claim, with what it rests on."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from smca_experiments.paired import DESCRIPTIONS


def number(value: float | None, digits: int = 3) -> str:
    """A value to ``digits`` significant digits, with its sign where it is a difference."""
    if value is None or math.isnan(value):
        return "n/a"
    if value == 0:
        return "0"
    if abs(value) >= 10 ** (digits + 2) or abs(value) < 10 ** -(digits + 1):
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}g}"


def signed(value: float | None, digits: int = 3) -> str:
    text = number(value, digits)
    return text if text.startswith("-") or text == "n/a" else f"+{text}"


def percent(value: float | None) -> str:
    if value is None or math.isnan(value):
        return "n/a"
    return f"{value:+.1f}%"


def p_value(value: float | None) -> str:
    """A p-value as computed (never rounded to 0)."""
    if value is None or math.isnan(value):
        return "n/a"
    return f"{value:.2g}" if value >= 1e-3 else f"{value:.1e}"


def interval(row: Mapping[str, Any]) -> str:
    if row["method"] == "deterministic":
        return f"{signed(row['diff'])} on every seed (deterministic: no test, its sign decides)"
    low = "-inf" if row["low"] is None or math.isinf(row["low"]) else signed(row["low"])
    high = "+inf" if row["high"] is None or math.isinf(row["high"]) else signed(row["high"])
    return f"{signed(row['diff'])} [{low}, {high}]"


def caption(family: Mapping[str, Any], m: int) -> str:
    return (
        f"n = {family['n']} paired seeds per claim (the first {family['n']} of the "
        f"confirmation root); interval and p: {DESCRIPTIONS[family['method']]}; correction: "
        f"Holm within the family of m = {m} claims, Benjamini-Hochberg q beside; alpha = "
        f"{family['alpha']}. **Bold**: confirmed, i.e. Holm's p < alpha in the declared "
        "direction; nothing else is bold."
    )


def markdown(summary: Mapping[str, Any]) -> str:
    registry = summary["registry"]
    declared = (
        f"committed as `{registry['commit']}`, read unchanged: declared before this run"
        if registry["committed"]
        else "**not committed as read: its claims were not declared before this run**"
    )
    lines = [
        "# Confirmation of the registered claims",
        "",
        f"Registry `{registry['path']}` (git blob `{registry['blob']}`), {declared}. Seeds: "
        f"`spawn_seeds({summary['confirmation_root']}, n)`, the confirmation root, which no "
        "development run used. Verdicts come from the registry's rule: confirmed (Holm's p "
        "< alpha, a - b in the declared direction), reversed (Holm's p < alpha, the other "
        "way), not confirmed (otherwise).",
        "",
    ]
    rows = summary["claims"]
    for name, family in summary["families"].items():
        mine = [r for r in rows if r["family"] == name]
        if not mine:
            continue
        m = len(family["claims"])
        lines += [f"## {name}", "", family["description"], ""]
        if family.get("hash"):
            reused = [r["id"] for r in mine if r["id"] in summary.get("reused", ())]
            lines += [
                f"Family definition hash `{family['hash']}`: every record of this family "
                "carries it, and a record made under another definition of the family is "
                "refused."
                + (
                    f" Reused from earlier runs in this folder: {', '.join(reused)}."
                    if reused
                    else ""
                ),
                "",
            ]
        lines += [caption(family, m), ""]
        lines += [
            "| claim | a - b | endpoint | n | mean a / mean b | a - b [95% interval] | % of b "
            "| d_z | p | p Holm | q BH | verdict |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for row in mine:
            verdict = row["verdict"]
            shown = f"**{verdict}**" if verdict == "confirmed" else verdict
            lines.append(
                f"| `{row['id']}` | {row['comparison']} | {row['endpoint']} | {row['n']} | "
                f"{number(row['mean_a'])} / {number(row['mean_b'])} | {interval(row)} | "
                f"{percent(row['percent_of_baseline'])} | {number(row['d_z'], 2)} | "
                f"{p_value(row['p'])} | {p_value(row['p_holm'])} | {p_value(row['q_bh'])} | "
                f"{shown} |"
            )
        unrun = mine[0]["not_run_in_family"]
        if unrun:
            lines += [
                "",
                f"Not run this time, counted as p = 1 in the correction: {', '.join(unrun)}.",
            ]
        lines += ["", "Statements:", ""]
        lines += [f"- `{r['id']}`: {r['statement']}" for r in mine]
        lines.append("")
    if summary["declared_not_run"]:
        lines += [
            "## Declared, not run",
            "",
            "These claims are in the registry but were not run this time (their family is "
            "pending, or --only left them out): "
            + ", ".join(f"`{c}`" for c in summary["declared_not_run"])
            + ".",
            "",
        ]
    lines.append(
        f"Seconds in the runs, summed over them: {summary['run_seconds']} (each run's CPU "
        "seconds where it records them, else its wall seconds; on a shared machine the wall "
        "seconds overstate the CPU)."
    )
    return "\n".join(lines) + "\n"
