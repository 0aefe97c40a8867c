"""The paper experiment's outputs: ``paper_summary.json``, ``paper_report.md`` and figures.

Figures 2-4 follow the paper's (energy, memory, learning efficiency at each reported
iteration), with every arm, 95% intervals, memory on a log axis, and a second panel with
MADQRL's improvement over Q-learning beside the paper's claimed values as markers; a
fifth figure draws the learning curves per window of iterations. Each caption states
the definition, n and the interval type.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from smca_experiments.field_report import field_markdown
from smca_experiments.formatting import (
    QUICK_NOTE,
    estimate,
    interval,
    number,
    p_value,
    percent,
    significance_note,
    significant,
)
from smca_experiments.paper_summary import METRIC, METRICS, PAPER_CLAIMS, improvement
from smca_experiments.report import atomic_write_text, write_json

from smca.files import atomic_write

FIGURES: tuple[tuple[int, str, str], ...] = (
    (2, "radio_energy_efficiency", "energy"),
    (3, "memory_bytes", "memory"),
    (4, "delivery_ratio", "learning"),
)
DEFINITIONS = {
    "radio_energy_efficiency": "delivered bits / (transmit energy + energy of the moves the "
    "learners chose), cumulative over iterations 1..k",
    "energy_efficiency": "delivered bits / whole-robot energy, cumulative",
    "delivery_ratio": "messages delivered / messages created (a message never sent is not "
    "delivered), cumulative",
    "success_rate": "messages delivered / transmissions attempted (success per attempt), "
    "cumulative",
    "transmit_energy_j": "A's (the senders') transmit energy, radiated and circuit, per iteration",
    "move_energy_j": "energy of the link moves the learners (or the oracle) chose, per iteration",
    "robot_energy_j": "the whole robots' energy (transmit, moves, idle or work), per iteration",
    "memory_bytes": "bytes of the learners that acted, at the end of iteration k (real "
    "arrays: table, parameters, optimiser state, target copy, allocated replay)",
}


def _pair(test: dict[str, Any], quick: bool) -> str:
    if not math.isfinite(test["low"]):
        return f"{number(test['diff'], sign=True)} (p n/a)"
    if test.get("method") == "deterministic":
        return f"{number(test['diff'], sign=True)} on every seed (deterministic, no t-test)"
    mark = "**" if significant(test, quick=quick) else ""
    holm = test.get("p_holm")
    corrected = "" if holm is None else f", p Holm {p_value(holm)}"
    diff = number(test["diff"], sign=True)
    around = interval(test["low"], test["high"], sign=True)
    return f"{mark}{diff}{mark} {around}, p {p_value(test['p'])}{corrected}"


def markdown_report(summary: dict[str, Any]) -> str:
    """The report: settings, per-arm tables, paired tests, claims with verdicts."""
    meta = summary["meta"]
    arms, labels, n = summary["arms"], summary["labels"], summary["n"]
    report = [str(k) for k in summary["iterations"]]
    last = report[-1]
    exp = meta["experiment"]
    settings = meta["settings"]
    slots = settings["slots"]
    title = "link (robots A and B)" if summary["scenario"] == "link" else "agriculture field"
    lines = [
        f"# The paper experiment: {title}, preset `{summary['preset']}`",
        "",
    ]
    if meta["quick"]:
        lines += [f"**{QUICK_NOTE[0].upper()}{QUICK_NOTE[1:]} about the paper.**", ""]
    lines += [
        f"n = {n} seeds per arm, every arm on the same seeds and channels; {slots} slots "
        f"per iteration; learners persist across iterations; reported at iterations "
        f"{', '.join(report)}. Per-arm intervals: 95% Student-t over seeds for bit/J and "
        "bytes, 95% percentile bootstrap over seeds for proportions. Differences: paired "
        "t-test over seeds (two-sided), 95% t interval of the mean difference.",
        "",
        f"CPU {meta['run_cpu_seconds']:.0f} s over all runs ({meta['run_wall_seconds']:.0f} s "
        f"of wall summed over the runs), wall {meta['wall_seconds']:.0f} s for this call "
        f"(a resumed sweep reruns only what is missing; {meta['machine']}); versions: "
        + ", ".join(f"{k} {v}" for k, v in meta["versions"].items() if k != "platform")
        + ".",
        "",
    ]
    diverged = {arm: c for arm, c in summary["diverged"].items() if c}
    if diverged:
        lines += [
            "**Diverged** (a learner's weights became non-finite): "
            + ", ".join(f"{arm} on {c} of {n} seeds" for arm, c in diverged.items())
            + ".",
            "",
        ]
    for metric in METRICS:
        lines += [
            f"## {metric.label} ({metric.unit}; {metric.better} is better)",
            "",
            f"{DEFINITIONS[metric.key]}. Mean [{metric.interval}], n = {n}.",
            "",
            "| arm | " + " | ".join(f"iteration {k}" for k in report) + f" | window to {last} |",
            "|---|" + "---|" * (len(report) + 1),
        ]
        for arm in arms:
            cells = [estimate(summary["stats"][arm][metric.key][k]) for k in report]
            cells.append(estimate(summary["window_stats"][arm][metric.key][last]))
            lines.append(f"| {labels[arm]} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _headroom(summary)
    lines += _paired_tables(summary)
    lines += _mu_table(summary)
    lines += _claims(summary)
    lines += _memory_table(summary)
    lines += _memory_capacity(summary)
    lines += _decisions_table(summary)
    if "interferer_level" in summary:
        lines += [
            "## The adaptive interferer",
            "",
            "Mean level (0..L) the adaptive interferers chose, per arm: "
            + ", ".join(f"{labels[a]} {v:.2f}" for a, v in summary["interferer_level"].items())
            + f" (utility {settings.get('interferer_utility')}).",
            "",
        ]
    if "field" in summary:
        lines.append(field_markdown(summary["field"], labels))
    lines += [
        "## Files",
        "",
        "`paper_runs.jsonl` (one line per run: per-iteration sums, learners' memory by part "
        "and decisions, CPU seconds), `paper_summary.json`, `fig2_energy.png`, "
        "`fig3_memory.png`, `fig4_learning.png`, `fig5_curves.png`.",
        "",
        f"Settings: {exp['scenario']} scenario, preset `{exp['preset']}`; every value is in "
        "`paper_summary.json` under `meta.settings`.",
        "",
    ]
    return "\n".join(lines)


def _headroom(summary: dict[str, Any]) -> list[str]:
    if "headroom" not in summary:
        return []
    head, n = summary["headroom"], summary["n"]
    last = str(summary["iterations"][-1])
    quick = bool(summary["meta"].get("quick"))
    out = [
        "## Headroom: the oracle over full power (radio energy efficiency, bit/J)",
        "",
        "The oracle knows each slot's true channel and the shadowing map; it is not a "
        "learner and bounds what one could win. Mean difference oracle - full power "
        f"[95% t interval], two-sided paired t-test p over n = {n} seeds, and Holm's p "
        "over the summary's pairwise family, which these tests belong to; "
        + significance_note(quick, corrected=True, marker="**bold**")
        + ". The share of the headroom each learner won is its own mean gain over full "
        "power / the oracle's.",
        "",
        "| iteration | cumulative | % of full power | last window | % of full power |",
        "|---|---|---|---|---|",
    ]
    for k in map(str, summary["iterations"]):
        cum, win = head["cumulative"][k], head["window"][k]
        out.append(
            f"| {k} | {_pair(cum, quick)} | {percent(cum['percent_of_full_power'])} | "
            f"{_pair(win, quick)} | {percent(win['percent_of_full_power'])} |"
        )
    shares = head["window"][last]["share_won"]
    if shares:
        out += [
            "",
            f"Share of the headroom won in the window to {last}: "
            + ", ".join(f"{summary['labels'][a]} {number(v, sign=True)}" for a, v in shares.items())
            + ".",
        ]
    out.append("")
    return out


def _mu_table(summary: dict[str, Any]) -> list[str]:
    if "mu_table_vs_random" not in summary:
        return []
    rows = summary["mu_table_vs_random"]
    n = summary["n"]
    quick = bool(summary["meta"].get("quick"))
    out = [
        '## The table over mu against random choices (the paper\'s "MDP has many variables")',
        "",
        "Q-Learning-SMCA's table over the quantised state sequence mu meets almost every "
        "state once, so it chooses among untried values, at random. Mean difference table "
        f"over mu - random [95% t interval], two-sided paired t-test p over n = {n} seeds, "
        "and Holm's p over the summary's pairwise family, which these tests belong to; "
        + significance_note(quick, corrected=True, marker="**bold**")
        + "; indistinguishable: the raw p >= 0.05 (the stricter reading: a correction "
        "would only call more of them indistinguishable).",
        "",
        "| metric | iteration | cumulative | last window | indistinguishable (window) |",
        "|---|---|---|---|---|",
    ]
    for key, by_kind in rows.items():
        for k in map(str, summary["iterations"]):
            cum, win = by_kind["cumulative"][k], by_kind["window"][k]
            out.append(
                f"| {METRIC[key].label} | {k} | {_pair(cum, quick)} | {_pair(win, quick)} | "
                f"{'yes' if win['indistinguishable'] else 'no'} |"
            )
    out.append("")
    return out


def _memory_capacity(summary: dict[str, Any]) -> list[str]:
    if "memory_vs_capacity" not in summary:
        return []
    mem = summary["memory_vs_capacity"]
    report = [str(k) for k in summary["iterations"]]
    out = [
        "## Memory as a function of E's capacity",
        "",
        "MADQRL's learner bytes (both robots) had its experience memory E held 500, 2000, "
        "10000 transitions (a ring, allocated whole) or every one (unbounded, Algorithm 1; "
        f"{mem['transition_bytes']} B a transition), its network, target and optimiser "
        "state as measured; the tables' bytes as measured. Mean over "
        f"n = {summary['n']} seeds (memory is deterministic given the decisions, so the "
        "verdict compares the means: no test, no interval).",
        "",
        "| learner | E | " + " | ".join(f"iteration {k}" for k in report) + " |",
        "|---|---|" + "---|" * len(report),
    ]
    for name, by_k in mem["bytes"]["madqrl"].items():
        verdict = mem.get("verdict", {}).get(name, {})
        cells = [
            number(by_k[k]) + (f" ({verdict[k].split(' ')[0]})" if k in verdict else "")
            for k in report
        ]
        out.append(f"| {summary['labels']['madqrl']} | {name} | " + " | ".join(cells) + " |")
    for arm in ("qlearning", "qlearning-compact"):
        if arm in mem["bytes"]:
            cells = [number(mem["bytes"][arm][k]) for k in report]
            out.append(f"| {summary['labels'][arm]} | - | " + " | ".join(cells) + " |")
    out += [
        "",
        "In brackets: the paper's memory claim (MADQRL smaller than Q-Learning-SMCA) "
        "reproduced or reversed at that capacity and iteration.",
        "",
    ]
    return out


def _paired_tables(summary: dict[str, Any]) -> list[str]:
    arms, labels, n = summary["arms"], summary["labels"], summary["n"]
    last = str(summary["iterations"][-1])
    quick = bool(summary["meta"].get("quick"))
    if "madqrl" not in arms:
        return []
    out = [
        f"## MADQRL-SMCA against each arm at iteration {last} (paired over {n} seeds)",
        "",
        f"Mean difference MADQRL - other [95% t interval], two-sided paired t-test p over "
        f"n = {n} seeds, and Holm's p over the summary's pairwise family of "
        f"{summary['families']['pairwise']['tests']} tests (the BH q beside it in "
        "paper_summary.json); "
        + significance_note(quick, corrected=True, marker="**bold**")
        + ". Cumulative over iterations 1..k and over the last window.",
        "",
        "| metric | other arm | cumulative | last window |",
        "|---|---|---|---|",
    ]
    for metric in METRICS:
        for other in arms:
            if other == "madqrl":
                continue
            cum = summary["paired"]["madqrl"][other][metric.key][last]
            win = summary["paired_window"]["madqrl"][other][metric.key][last]
            cells = f"{_pair(cum, quick)} | {_pair(win, quick)}"
            out.append(f"| {metric.label} | {labels[other]} | {cells} |")
    out.append("")
    return out


def _claims(summary: dict[str, Any]) -> list[str]:
    if "claims" not in summary:
        return []
    n = summary["n"]
    quick = bool(summary["meta"].get("quick"))
    out = [
        "## The paper's claims: MADQRL-SMCA over Q-Learning-SMCA",
        "",
        f"Our improvement (MADQRL - Q-learning) / Q-learning in % (for memory, less is "
        f"better; n/a where the Q-learning mean or its interval's low end is not above 0), "
        f"the paired t-test over n = {n} seeds (95% t interval) with Holm's "
        f"correction over the family of the {summary['families']['paper claims']['tests']} "
        "claim tests (every claim at every reported iteration: nested sums of the same "
        "runs, so correlated looks, not separate confirmations; the BH q beside it in "
        "paper_summary.json); Holm's p < 0.05 decides (a quick run decides nothing); "
        + significance_note(quick, corrected=True, marker="**bold**")
        + "; the paper's figure. "
        "The paper's conclusion gives 49.192% for energy, where its section III gives "
        "41.192% on average.",
        "",
        "The paper's figures: "
        + "; ".join(
            f"{c['label']} "
            + ", ".join(f"+{v:.2f}% at {k}" for k, v in c["values"].items())
            + f" (average +{c['average']:.2f}%)"
            for c in PAPER_CLAIMS.values()
        )
        + ".",
        "",
        "| claim | iteration | ours | paired diff [95% CI], p | paper | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for claim in summary["claims"].values():
        for k, row in claim["at"].items():
            paper = row["paper_percent"]
            paper_text = "not reported" if paper is None else f"+{paper:.2f}%"
            ours_text = percent(row["ours_percent"])
            out.append(
                f"| {claim['label']} | {k} | {ours_text} | {_pair(row, quick)} | {paper_text} | "
                f"{row['verdict']} |"
            )
        out.append(f"| {claim['label']} | overall | | | | {claim['overall']} |")
    out.append("")
    return out


def _memory_table(summary: dict[str, Any]) -> list[str]:
    out = [
        "## Learner memory by part (mean bytes per run at the end, all learners that acted)",
        "",
        "| arm | parts | total | never acted (runs) |",
        "|---|---|---|---|",
    ]
    for arm, mem in summary["memory_breakdown"].items():
        if not mem["parts"] and not mem["never_acting"]:
            continue
        parts = ", ".join(f"{k} {number(v)}" for k, v in mem["parts"].items())
        never = ", ".join(f"{k} ({v})" for k, v in mem["never_acting"].items()) or "none"
        label = summary["labels"][arm]
        out.append(f"| {label} | {parts} | {number(mem['total_bytes'])} | {never} |")
    out += [
        "",
        "Learners that never acted are left out of the totals (and of `memory_bytes`); "
        "`replay_filled` is the used part of the allocated replay and is not added.",
        "",
    ]
    return out


def _decisions_table(summary: dict[str, Any]) -> list[str]:
    report = [str(k) for k in summary["iterations"]]
    out = [
        "## Decisions made and exploration",
        "",
        "Mean decisions per learner by each reported iteration (cumulative), and the "
        "epsilon of its schedule after that many decisions (MADQRL's first W decisions "
        "are random).",
        "",
        "| arm | learner | " + " | ".join(f"by {k}" for k in report) + " |",
        "|---|---|" + "---|" * len(report),
    ]
    for arm, learners in summary["decisions"].items():
        for name, row in learners.items():
            eps = row.get("epsilon")
            cells = " | ".join(
                f"{row[k]:.0f}" + ("" if eps is None else f" (epsilon {eps[k]:.3f})")
                for k in report
            )
            out.append(f"| {summary['labels'][arm]} | {name} | {cells} |")
    out.append("")
    return out


# --- figures -----------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


COLOURS = {
    "madqrl": "#4C72B0",
    "qlearning": "#DD8452",
    "qlearning-compact": "#C44E52",
    "full-power": "#55A868",
    "random": "#8172B2",
    "oracle": "#222222",
}


def figure(path: Path, summary: dict[str, Any], number: int, key: str, claim: str) -> Path:
    """Fig. ``number``: every arm's ``key`` by iteration (left), MADQRL's improvement over
    Q-learning with the paper's claims as markers (right)."""
    plt = _pyplot()
    metric = METRIC[key]
    arms, labels, n = summary["arms"], summary["labels"], summary["n"]
    report = summary["iterations"]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.6), gridspec_kw={"width_ratios": [3, 2]})
    width = 0.8 / len(arms)
    for j, arm in enumerate(arms):
        values = [summary["stats"][arm][key][str(k)] for k in report]
        xs = [i + (j - (len(arms) - 1) / 2) * width for i in range(len(report))]
        means = [v["mean"] for v in values]
        errors = [
            [0.0 if math.isnan(v["low"]) else max(v["mean"] - v["low"], 0.0) for v in values],
            [0.0 if math.isnan(v["high"]) else max(v["high"] - v["mean"], 0.0) for v in values],
        ]
        if key == "memory_bytes" and all(m <= 0 for m in means):
            continue
        left.bar(
            xs,
            [max(m, 1e-9) if key == "memory_bytes" else m for m in means],
            width=width,
            yerr=errors,
            capsize=3,
            label=labels[arm],
            color=COLOURS.get(arm, "#999999"),
            edgecolor="black",
            linewidth=0.4,
        )
    left.set_xticks(range(len(report)), [str(k) for k in report])
    left.set_xlabel("iterations")
    left.set_ylabel(f"{metric.label} ({metric.unit})")
    if key == "memory_bytes":
        _log_axis(left)
    left.grid(axis="y", alpha=0.3)
    left.yaxis.set_major_formatter(_number_ticks())
    left.set_title(f"Fig. {number}: {metric.label}", fontsize=10)
    if "claims" in summary:
        rows = summary["claims"][claim]["at"]
        ours = [rows[str(k)]["ours_percent"] for k in report]
        base = [summary["stats"]["qlearning"][key][str(k)]["mean"] for k in report]
        lows, highs = [], []
        for k, b in zip(report, base, strict=True):
            row = rows[str(k)]
            if not (math.isfinite(row["ours_percent"]) and math.isfinite(row["low"])):
                lows.append(0.0)
                highs.append(0.0)
                continue
            sign = -1.0 if metric.better == "lower" else 1.0
            ends = sorted((sign * row["low"] / b * 100.0, sign * row["high"] / b * 100.0))
            o = rows[str(k)]["ours_percent"]
            lows.append(max(o - ends[0], 0.0))
            highs.append(max(ends[1] - o, 0.0))
        right.errorbar(
            range(len(report)),
            ours,
            yerr=[lows, highs],
            fmt="o",
            capsize=4,
            color=COLOURS["madqrl"],
            label="ours (paired 95% CI / Q-learning mean)",
        )
        paper = [PAPER_CLAIMS[claim]["values"].get(k) for k in report]
        px = [i for i, v in enumerate(paper) if v is not None]
        right.scatter(
            px,
            [paper[i] for i in px],
            marker="*",
            s=120,
            color="black",
            zorder=3,
            label="the paper's claim",
        )
        right.axhline(0.0, color="grey", linewidth=0.8)
        right.set_xticks(range(len(report)), [str(k) for k in report])
        right.set_xlabel("iterations")
        right.set_ylabel("MADQRL over Q-learning (%)")
        right.grid(axis="y", alpha=0.3)
        right.set_title("improvement over Q-Learning-SMCA", fontsize=10)
    else:
        right.axis("off")
    quick = bool(summary.get("meta", {}).get("quick"))
    right_text = (
        "; right: (MADQRL - Q-learning) / Q-learning"
        f"{' (less is better, sign flipped)' if metric.better == 'lower' else ''}, 95% "
        "paired t interval over the same n (an interval, not adjusted for the family; Holm's "
        "p over the claims' family and the BH q are in paper_report.md), no point where "
        "the Q-learning baseline or its interval reaches 0; stars: the paper's values"
        if "claims" in summary
        else " (no Q-Learning-SMCA arm: no comparison with the paper's claims)"
    )
    caption = (
        f"{metric.label}: {DEFINITIONS[key]}. Mean over n = {n} seeds per arm with "
        f"{metric.interval} intervals{right_text}. "
        f"{summary['scenario']} scenario, preset {summary['preset']}."
    )
    _mark_quick(fig, quick)
    if quick:
        caption = f"{QUICK_NOTE[0].upper()}{QUICK_NOTE[1:]}. {caption}"
    fig.text(0.01, 0.01, caption, fontsize=7, wrap=True, va="bottom")
    # one legend for both panels, below them and above the caption: it never covers a bar,
    # and long arm names keep their own width
    handles, names = left.get_legend_handles_labels()
    if "claims" in summary:
        more = right.get_legend_handles_labels()
        handles, names = handles + more[0], names + more[1]
    fig.legend(
        handles,
        names,
        fontsize=7,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.08),
        ncol=2,
        frameon=False,
    )
    fig.tight_layout(rect=(0, 0.26, 1, 0.95 if quick else 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return path


def curves_figure(path: Path, summary: dict[str, Any]) -> Path:
    """Learning curves per window of iterations for the headline metrics."""
    plt = _pyplot()
    keys = ("radio_energy_efficiency", "delivery_ratio", "memory_bytes")
    curves = summary["curves"]
    centres = [(s + e) / 2 for s, e in curves["windows"]]
    fig, axes = plt.subplots(1, len(keys), figsize=(13, 4.2))
    for ax, key in zip(axes, keys, strict=True):
        metric = METRIC[key]
        for arm in summary["arms"]:
            rows = curves[arm][key]
            means = [r["mean"] for r in rows]
            if key == "memory_bytes" and not any(means):
                continue
            ax.plot(
                centres,
                means,
                marker="o",
                ms=3,
                label=summary["labels"][arm],
                color=COLOURS.get(arm),
            )
            lows = [r["low"] if math.isfinite(r["low"]) else r["mean"] for r in rows]
            highs = [r["high"] if math.isfinite(r["high"]) else r["mean"] for r in rows]
            ax.fill_between(centres, lows, highs, alpha=0.15, color=COLOURS.get(arm))
        if key == "memory_bytes":
            _log_axis(ax)
        ax.yaxis.set_major_formatter(_number_ticks())
        ax.set_xlabel("iteration (window centre)")
        ax.set_ylabel(f"{metric.label} ({metric.unit})")
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        fontsize=7,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.075),
        ncol=len(labels),
        frameon=False,
    )
    quick = bool(summary.get("meta", {}).get("quick"))
    _mark_quick(fig, quick)
    fig.text(
        0.01,
        0.01,
        ("Quick run: no claim. " if quick else "")
        + f"Learning curves: each point is one window of {curves['windows'][0][1]} iterations "
        f"(not cumulative); mean over n = {summary['n']} seeds, shaded 95% intervals "
        "(t for bit/J and bytes, percentile bootstrap for proportions); no test is drawn, so "
        "no correction applies; memory at each window's end. "
        f"{summary['scenario']} scenario, preset {summary['preset']}.",
        fontsize=7,
        wrap=True,
    )
    fig.tight_layout(rect=(0, 0.15, 1, 0.95 if quick else 1))
    atomic_write(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return path


def _log_axis(ax: Any) -> None:
    """A log axis with ticks at 1, 2 and 5 of each decade, all in the number format (the
    default minor labels would read ``2 x 10^6`` beside ``1M``)."""
    from matplotlib.ticker import LogLocator, NullFormatter

    ax.set_yscale("log")
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _number_ticks():
    """Axis ticks in the reports' number format (``2M``, not an offset ``1e6``)."""
    from matplotlib.ticker import FuncFormatter

    return FuncFormatter(lambda value, _: number(value))


def _mark_quick(fig: Any, quick: bool) -> None:
    """A quick run's figure says so at its top, in red."""
    if quick:
        fig.suptitle(
            "QUICK RUN, NO CLAIM: too few seeds and iterations to decide anything",
            color="#B00000",
            fontsize=10,
        )


def write_outputs(out: Path, summary: dict[str, Any]) -> None:
    """``paper_summary.json``, ``paper_report.md`` and the five figures into ``out``."""
    write_json(out / "paper_summary.json", _json_safe(summary))
    atomic_write_text(out / "paper_report.md", markdown_report(summary))
    for figure_number, key, claim in FIGURES:
        name = {2: "energy", 3: "memory", 4: "learning"}[figure_number]
        figure(out / f"fig{figure_number}_{name}.png", summary, figure_number, key, claim)
    curves_figure(out / "fig5_curves.png", summary)


def _json_safe(value: Any) -> Any:
    """NaN and infinities as null (strict JSON)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


__all__ = ["improvement", "markdown_report", "write_outputs"]
