"""The field's own verdicts: the headroom, the share of it each arm wins, the energies apart.

Read from the paper experiment's records of the field (``paper_runs.jsonl``), over the
last window (the iterations after the last but one reported iteration, up to the last)
and cumulatively (1..last). Per seed, radio energy efficiency is a ratio of sums.

- **Headroom**: ``oracle - full-power`` on radio bit/J, paired over seeds (two-sided
  paired t, 95% t interval), also as a percentage of full power's mean.
- **Share of the headroom** of an arm: ``(arm - full-power) / (oracle - full-power)``
  as a ratio of means; the claim "at least half" is tested on the per-seed difference
  ``(arm - full-power) - 0.5 (oracle - full-power)`` (paired t, its sign).
- **Energies apart**, per iteration: transmit, moves for the link (repositioning steps),
  and the whole robots' (transmit, all motion, work).
- **The table over mu against random**: their paired difference and, for "indistinguishable
  from random", two one-sided tests (TOST) that it lies within +-``EQUIVALENCE_SHARE`` of
  random's mean (paired t).
- **Success per attempt** (successful / attempted transmissions): the field's learning
  efficiency. A failed message is retried on the next slot's stream until it gets
  through, so the delivery ratio counts only the messages still pending when the episode
  ends (made late, or behind a bad link); success per attempt is what a better link
  changes in every slot.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from smca_experiments.stats import bootstrap_mean_interval, mean_ci, paired_t

ENERGY_KEYS: tuple[str, ...] = ("transmit_energy_j", "move_energy_j", "robot_energy_j")
EQUIVALENCE_SHARE = 0.05
"""The report's margin for "the table over mu is indistinguishable from random": +-5% of
random's mean radio bit/J, small beside the gaps the claims are about (MADQRL over full
power, +12% in the first default run). The claims registry declares its own margin."""


def _window(iterations: Sequence[int]) -> tuple[int, int]:
    """(start, stop) 0-based slice of the last window."""
    last = iterations[-1]
    start = iterations[-2] if len(iterations) > 1 else 0
    return start, last


def _ratio(per: dict[str, list], num: str, den: str, start: int, stop: int) -> float:
    d = float(np.sum(per[den][start:stop]))
    return float(np.sum(per[num][start:stop])) / d if d > 0 else 0.0


def _per_seed(records: Sequence[dict], arms: Sequence[str]) -> dict[str, list[dict]]:
    by_arm: dict[str, dict[int, dict]] = {arm: {} for arm in arms}
    for record in records:
        arm = record["config"]["arm"]
        if arm in by_arm:
            by_arm[arm][record["seed"]] = record["result"]["per_iteration"]
    seeds = sorted(set.intersection(*(set(v) for v in by_arm.values()))) if by_arm else []
    return {arm: [by_arm[arm][s] for s in seeds] for arm in arms}


def _test(a: Sequence[float], b: Sequence[float]) -> dict[str, float]:
    t = paired_t(a, b)
    return {"diff": t.diff, "low": t.low, "high": t.high, "p": t.p, "n": t.n}


def field_summary(records: Sequence[dict], arms: Sequence[str], iterations: Sequence[int]):
    """The field's verdicts as plain numbers (see the module docstring)."""
    runs = _per_seed(records, arms)
    start, stop = _window(iterations)
    spans = {"window": (start, stop), "cumulative": (0, stop)}
    out: dict[str, Any] = {
        "window": [start + 1, stop],
        "n": len(next(iter(runs.values()))) if runs else 0,
        "interval": "95% Student-t over seeds; between arms paired t over seeds, two-sided",
        "correction": "none (each comparison is reported on its own)",
        "arms": {},
    }
    ee: dict[str, dict[str, list[float]]] = {}
    for arm, pers in runs.items():
        row: dict[str, Any] = {}
        ee[arm] = {}
        for span, (a, b) in spans.items():
            values = [_ratio(p, "delivered_bits", "radio_energy_j", a, b) for p in pers]
            ee[arm][span] = values
            row[f"radio_energy_efficiency_{span}"] = _interval(values)
            row[f"success_per_attempt_{span}"] = _interval(
                [_ratio(p, "successes", "attempts", a, b) for p in pers], proportion=True
            )
            row[f"delivery_ratio_{span}"] = _interval(
                [_ratio(p, "messages_delivered", "messages_created", a, b) for p in pers],
                proportion=True,
            )
        for key in (*ENERGY_KEYS, "repositions"):
            if pers and key in pers[0]:
                row[f"{key}_per_iteration_window"] = _interval(
                    [float(np.mean(p[key][start:stop])) for p in pers]
                )
        out["arms"][arm] = row
    if "oracle" in ee and "full-power" in ee:
        out["headroom"] = {}
        for span in spans:
            oracle, full = ee["oracle"][span], ee["full-power"][span]
            test = _test(oracle, full)
            test["percent_of_full_power"] = 100.0 * test["diff"] / float(np.mean(full))
            out["headroom"][span] = test
        out["share_of_headroom"] = {}
        for arm in ee:
            if arm in ("oracle", "full-power"):
                continue
            out["share_of_headroom"][arm] = {}
            for span in spans:
                oracle, full, mine = (np.array(ee[k][span]) for k in ("oracle", "full-power", arm))
                head = float(np.mean(oracle - full))
                share = float(np.mean(mine - full)) / head if head else float("nan")
                half = _test(mine - full - 0.5 * (oracle - full), np.zeros(len(full)))
                over = _test(mine, full)
                over["percent_of_full_power"] = 100.0 * over["diff"] / float(np.mean(full))
                out["share_of_headroom"][arm][span] = {
                    "share": share,
                    "minus_half_headroom": half,
                    "minus_full_power": over,
                }
    if "qlearning" in ee and "random" in ee:
        from smca_experiments.paired import equivalence_p

        out["table_over_mu_vs_random"] = {}
        for span in spans:
            mu, rnd = ee["qlearning"][span], ee["random"][span]
            test = _test(mu, rnd)
            margin = EQUIVALENCE_SHARE * abs(float(np.mean(rnd)))
            test["margin"] = margin
            test["p_equivalence"] = (
                equivalence_p(mu, rnd, margin) if margin > 0 and len(mu) > 1 else float("nan")
            )
            out["table_over_mu_vs_random"][span] = test
    if "madqrl" in ee and "qlearning-compact" in ee:
        out["madqrl_minus_compact"] = {
            span: _test(ee["madqrl"][span], ee["qlearning-compact"][span]) for span in spans
        }
    return out


def _interval(values: Sequence[float], proportion: bool = False) -> dict[str, float]:
    """Mean and 95% interval over seeds: Student-t, or the percentile bootstrap for a
    proportion (so that it stays in [0, 1])."""
    got = bootstrap_mean_interval(values) if proportion else mean_ci(values)
    return {"mean": got.mean, "low": got.low, "high": got.high, "n": got.n}


def _num(v: float) -> str:
    if not np.isfinite(v):
        return "n/a"
    a = abs(v)
    if a >= 1e6:
        return f"{v / 1e6:.3g}M"
    if a >= 1e4:
        return f"{v / 1e3:.3g}k"
    if a >= 100:
        return f"{v:.0f}"
    return f"{v:.3g}"


def _p(p: float) -> str:
    return "n/a" if not np.isfinite(p) else ("< 0.001" if p < 0.001 else f"{p:.3f}")


def _p_cell(p: float) -> str:
    shown = _p(p)
    return shown if shown.startswith("<") or shown == "n/a" else f"= {shown}"


def _test_cell(t: dict[str, float], signed: bool = True) -> str:
    sign = "+" if signed and t["diff"] > 0 else ""
    return f"{sign}{_num(t['diff'])} [{_num(t['low'])}, {_num(t['high'])}], p {_p_cell(t['p'])}"


def field_markdown(summary: dict[str, Any], labels: dict[str, str]) -> str:
    """The field's section of the report."""
    lo, hi = summary["window"]
    n = summary["n"]
    lines = [
        "## The field's headroom and what each arm wins of it",
        "",
        f"n = {n} paired seeds; last window = iterations {lo}-{hi}; mean [95% t interval]; "
        "paired t over seeds, two-sided; no correction (each row is its own comparison).",
        "",
    ]
    head = summary.get("headroom")
    if head:
        lines += [
            "| headroom (oracle - full power), radio bit/J | last window | cumulative |",
            "|---|---|---|",
            "| difference | "
            + " | ".join(
                f"{_test_cell(head[s])} ({head[s]['percent_of_full_power']:+.0f}%)"
                for s in ("window", "cumulative")
            )
            + " |",
            "",
            "| arm | share of the headroom, last window | arm - full power, last window | "
            "(arm - full power) - half the headroom, last window |",
            "|---|---|---|---|",
        ]
        for arm, spans in summary["share_of_headroom"].items():
            w = spans["window"]
            over = w["minus_full_power"]
            half = _test_cell(w["minus_half_headroom"])
            lines.append(
                f"| {labels.get(arm, arm)} | {w['share']:.2f} | {_test_cell(over)} "
                f"({over['percent_of_full_power']:+.0f}%) | {half} |"
            )
        lines.append("")
    if "madqrl_minus_compact" in summary:
        t = summary["madqrl_minus_compact"]
        lines += [
            "MADQRL-SMCA - Q-learning (compact table), radio bit/J: last window "
            f"{_test_cell(t['window'])}; cumulative {_test_cell(t['cumulative'])}.",
            "",
        ]
    if "table_over_mu_vs_random" in summary:
        cells = []
        for span, name in (("window", "last window"), ("cumulative", "cumulative")):
            t = summary["table_over_mu_vs_random"][span]
            cells.append(
                f"{name} {_test_cell(t)}, within +-{_num(t['margin'])} "
                f"({EQUIVALENCE_SHARE:.0%} of random's mean): two one-sided tests p "
                f"{_p_cell(t['p_equivalence'])}"
            )
        lines += [
            "Q-Learning-SMCA (table over mu) - random, radio bit/J: " + "; ".join(cells) + ".",
            "",
        ]
    lines += [
        f"Energies apart and success per attempt, per arm (last window, iterations {lo}-{hi}; "
        f"mean [95% interval] over n = {n} seeds: Student-t, percentile bootstrap for the "
        "proportions; no correction). Success per attempt is the field's "
        "learning efficiency: a failed message is retried on the next slot's stream until "
        "it gets through, so the delivery ratio counts only what the retries had not "
        "delivered when the episode ended, whatever the policy did before.",
        "",
        "| arm | radio bit/J | transmit J / iteration | link-move J / iteration | "
        "whole-robot J / iteration | repositioning steps / iteration | success per "
        "attempt | delivery ratio |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for arm, row in summary["arms"].items():

        def cell(key: str, row: dict = row) -> str:
            v = row.get(key)
            if v is None:
                return "-"
            return f"{_num(v['mean'])} [{_num(v['low'])}, {_num(v['high'])}]"

        lines.append(
            f"| {labels.get(arm, arm)} | {cell('radio_energy_efficiency_window')} | "
            f"{cell('transmit_energy_j_per_iteration_window')} | "
            f"{cell('move_energy_j_per_iteration_window')} | "
            f"{cell('robot_energy_j_per_iteration_window')} | "
            f"{cell('repositions_per_iteration_window')} | "
            f"{cell('success_per_attempt_window')} | {cell('delivery_ratio_window')} |"
        )
    lines.append("")
    return "\n".join(lines)
