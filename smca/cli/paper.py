"""``smca experiment paper``: MADQRL-SMCA against Q-Learning-SMCA, beside the paper's claims."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.shell import InputError, positive_int
from smca.cli.sweep import add_sweep_arguments, sweep_options


def add_parser(experiments: Any) -> None:
    paper = experiments.add_parser("paper", help="MADQRL vs Q-learning in the field (the paper)")
    paper.add_argument("--seeds", type=positive_int, default=10, help="seeds per learner")
    paper.add_argument(
        "--iterations",
        default="25,50,75,100",
        help="iterations to report, comma separated (default 25,50,75,100)",
    )
    paper.add_argument("--slots", type=positive_int, default=50, help="slots per iteration")
    paper.add_argument("--out", default="runs/paper", help="results folder (resumable)")
    paper.add_argument(
        "--quick",
        action="store_true",
        help="a one-minute version: 2 seeds, 10 slots, a tenth of the iterations",
    )
    add_sweep_arguments(paper)
    paper.set_defaults(handler=experiment_paper, seeds_given=None)


def experiment_paper(args: argparse.Namespace, console: Console) -> int:
    from experiments.paper import LABELS, LEARNERS, METRICS, PAPER_CLAIMS, run_paper

    try:
        iterations = sorted({int(k) for k in args.iterations.split(",") if k.strip()})
    except ValueError:
        raise InputError(
            f"--iterations: expected numbers like 25,50,75,100, got {args.iterations!r}"
        ) from None
    if not iterations or iterations[0] < 1:
        raise InputError("--iterations: every iteration must be at least 1")
    seeds, slots = args.seeds, args.slots
    if args.quick:
        seeds = min(seeds, 2) if args.seeds_given is None else seeds
        slots = min(slots, 10)
        iterations = [max(1, k // 10) for k in iterations]
    out = Path(args.out)
    result = run_paper(out, seeds=seeds, iterations=iterations, slots=slots, **sweep_options(args))
    table = Table(
        title=f"MADQRL-SMCA vs Q-Learning-SMCA: {seeds} seeds, {slots} slots/iteration",
        header_style="bold",
    )
    table.add_column("metric")
    table.add_column("iteration", justify="right")
    for learner in LEARNERS:
        table.add_column(LABELS[learner], justify="right")
    table.add_column("ours", justify="right")
    table.add_column("paper", justify="right")
    for metric, label, _ in METRICS:
        for k in [str(k) for k in iterations] + ["average"]:
            row = [label if k == str(iterations[0]) else "", k]
            for learner in LEARNERS:
                value = result["stats"][learner][metric].get(k)
                row.append("" if value is None else f"{value['mean']:.4g}")
            gain = result["improvement"][metric][k]
            claim = PAPER_CLAIMS[metric].get(int(k) if k != "average" else "average")
            row += [f"{gain:+.1f}%", "-" if claim is None else f"+{claim:.2f}%"]
            table.add_row(*row)
    console.print(table)
    console.print(
        f"wrote {out}/paper_report.md, paper_summary.json and fig2-4 PNGs "
        f"in {result['wall_seconds']:.0f} s"
    )
    return 0
